"""``trajscale reproduce``: both simulations of the paper, six runs, CSVs, figures and a summary,
written atomically into one folder."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator, Mapping

from trajscale import plots, scenario
from trajscale.simulation import Trace, simulate_scenario

#: The paper's circle (docs/positioning-tool.md), for the figures.
CENTRE, RADIUS = (0.18, 0.75), 0.08

#: (scenario, figure of the CoM paths, figure of the travel times) per simulation.
SIMULATIONS = {
    "sim1": ("paper_sim1", "fig5.png", "fig6.png"),
    "sim2": ("paper_sim2", "fig7.png", "fig8.png"),
}


def write_atomically(out: Path) -> "AtomicDir":
    """A context manager yielding a temporary sibling folder that replaces ``out`` on success."""
    return AtomicDir(out)


class AtomicDir:
    """Writes go to a temporary folder next to ``out``; on success it is renamed into place, so
    ``out`` is always either the old complete result or the new complete one."""

    def __init__(self, out: Path):
        self.out = Path(out)

    def __enter__(self) -> Path:
        self.out.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.partial-", dir=self.out.parent))
        return self.tmp

    def __exit__(self, kind, value, tb) -> bool:
        if kind is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            return False
        old = None
        if self.out.exists():
            old = self.out.with_name(f".{self.out.name}.old-{os.getpid()}")
            os.rename(self.out, old)
        os.rename(self.tmp, self.out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return False


def run(out: str | os.PathLike[str] = "out/paper", *, figures: bool = True, echo: bool = True) -> dict:
    """Runs both simulations and writes ``sim*/RUN.csv``, figures and ``summary.json`` into
    ``out``; returns the summary."""
    results = {sim: simulate_scenario(scenario.builtin(name)) for sim, (name, _, _) in SIMULATIONS.items()}
    summary = {sim: {run: trace.summary for run, trace in runs.items()} for sim, runs in results.items()}
    with write_atomically(Path(out)) as tmp:
        for sim, runs in results.items():
            (tmp / sim).mkdir()
            for name, trace in runs.items():
                trace.to_csv(tmp / sim / f"{name}.csv")
        if figures:
            _figures(results, tmp)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if echo:
        print(format_table(summary))
        print(f"\nwrote {out}/ (sim1/, sim2/, fig5-8.png, summary.json)")
    return summary


def _figures(results: Mapping[str, Mapping[str, Trace]], tmp: Path) -> None:
    for sim, (name, paths_fig, times_fig) in SIMULATIONS.items():
        runs = results[sim]
        label = f"{sim} ({name})"
        plots.com_paths(runs, CENTRE, RADIUS, f"Path of the arm's centre of mass, {label}", tmp / paths_fig)
        plots.travel_times(runs, f"Time of the motion, {label}", tmp / times_fig)
        plots.errors_and_rates(runs, f"Error and rate, {label}", tmp / f"{sim}_error_rate.png")


COLUMNS = [
    ("travel_time", "travel [s]", "{:.3f}"),
    ("max_error", "max err [%]", "{:.2f}"),
    ("max_error_2nd_half", "max err 2nd half [%]", "{:.2f}"),
    ("rms_error", "rms err [%]", "{:.2f}"),
    ("path_length", "CoM path [m]", "{:.4f}"),
    ("max_torque", "max |tau| [N, N·m]", None),
    ("saturation_time", "saturated [s]", "{:.3f}"),
]


def _rows(summary: Mapping[str, Mapping[str, dict]]) -> Iterator[list[str]]:
    for sim, runs in summary.items():
        for name, s in runs.items():
            cells = [sim, name]
            for key, _, fmt in COLUMNS:
                value = s[key]
                cells.append(f"{value[0]:.1f}, {value[1]:.2f}" if fmt is None else fmt.format(value))
            yield cells


def format_table(summary: Mapping[str, Mapping[str, dict]]) -> str:
    """The summary as an aligned text table."""
    header = ["sim", "run"] + [title for _, title, _ in COLUMNS]
    rows = [header, *_rows(summary)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(c.rjust(w) if i > 1 else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))) for r in rows]
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(lines)
