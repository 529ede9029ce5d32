"""Text tables of runs' figures of merit (``trajscale run`` and ``reproduce``): one row per run and
one per stretched twin, failures included, with the error ratio against the twin."""

from __future__ import annotations

from typing import Any, Iterator, Mapping

from trajscale import stretched

#: (key, title, format) of each column after the group, run and status; None formats a list.
COLUMNS = [
    ("travel_time", "travel [s]", "{:.3f}"),
    ("max_error", "max err", "{:.2f}"),
    ("max_error_2nd_half", "max err 2nd half", "{:.2f}"),
    ("rms_error", "rms err", "{:.2f}"),
    ("unit", "unit", "{}"),
    ("error_ratio", "2nd half / stretched", "{:.2f}"),
    ("path_length", "tool path [m]", "{:.4f}"),
    ("max_torque", "max |tau| per joint", None),
    ("saturation_time", "saturated [s]", "{:.3f}"),
]


def _cells(group: str, name: str, s: Mapping[str, Any]) -> list[str]:
    cells = [group, name, s.get("status", "ok")]
    for key, _, fmt in COLUMNS:
        value = s.get(key)
        if value is None:
            cells.append("-")
        elif fmt is None:
            cells.append(", ".join("-" if v is None else f"{v:.3g}" for v in value))
        else:
            cells.append(fmt.format(value))
    return cells


def _rows(summary: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> Iterator[list[str]]:
    for group, runs in summary.items():
        for name, s in runs.items():
            yield _cells(group, name, s)
            if "stretched" in s:
                yield _cells(group, stretched.name(name), {"unit": s.get("unit"), **s["stretched"]})


def format_table(summary: Mapping[str, Mapping[str, Mapping[str, Any]]], group: str = "sim") -> str:
    """``{group: {run: summary}}`` as an aligned text table; a twin's row follows its run's."""
    header = [group, "run", "status"] + [title for _, title, _ in COLUMNS]
    rows = [header, *_rows(summary)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(c.rjust(w) if i > 2 else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))) for r in rows]
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(lines)


def failures(summary: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> list[str]:
    """``group/run: error`` of every failed run and twin."""
    out = []
    for group, runs in summary.items():
        for name, s in runs.items():
            for who, entry in ((name, s), (stretched.name(name), s.get("stretched", {}))):
                if entry.get("status") == "failed":
                    out.append(f"{group}/{who}: {entry.get('error')}")
    return out


def count(summary: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> int:
    """Runs and twins in the summary."""
    return sum(1 + ("stretched" in s) for runs in summary.values() for s in runs.values())
