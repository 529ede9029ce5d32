"""Result tables as Parquet and CSV: one row per simulation (or per trial), one flat column per
setting and metric, readable with pandas or polars."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence


def flatten(row: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """A row with every nested table spread over key paths (``{"scaler": {"e1": 1}}`` →
    ``scaler.policy.e1``) and every list over columns ``key_0, key_1, ...`` (``max_torque`` →
    ``max_torque_0, max_torque_1``), so that every column holds a number, a string, a bool or
    None."""
    flat: dict[str, Any] = {}
    for key, value in row.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, f"{name}."))
        elif isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                flat.update(flatten({f"{name}_{i}": v}))
        else:
            flat[name] = value
    return flat


def settings_columns(settings: Mapping[str, Any]) -> dict[str, Any]:
    """Settings (resolved tables, or overrides) as flat columns named by key path; a key of
    ``[scaler]`` given alone (``t_check``) is ``scaler.t_check``, as the scenario reads it."""
    from trajscale._core import SCALER_KEYS

    return flatten({SCALER_KEYS.get(k, k): v for k, v in settings.items()})


def columns(rows: Iterable[Mapping[str, Any]]) -> list[str]:
    """Every key of the rows, in the order first seen."""
    seen: dict[str, None] = {}
    for row in rows:
        seen.update(dict.fromkeys(row))
    return list(seen)


def write_table(rows: Sequence[Mapping[str, Any]], path: str | os.PathLike[str], *, formats: Sequence[str] = ("parquet", "csv")) -> list[Path]:
    """Writes ``rows`` (flattened, a missing key is null) to ``path`` with each suffix in
    ``formats``; each file is written next to its place and renamed, so a reader never sees half
    a table. Returns the paths written."""
    flat = [flatten(r) for r in rows]
    names = columns(flat)
    written = []
    for fmt in formats:
        target = Path(path).with_suffix(f".{fmt}")
        tmp = target.with_name(f".{target.name}.tmp")
        {"parquet": _parquet, "csv": _csv}[fmt](flat, names, tmp)
        tmp.replace(target)
        written.append(target)
    return written


def _parquet(rows: list[dict[str, Any]], names: list[str], path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: pa.array([r.get(name) for r in rows], type=_arrow_type(rows, name)) for name in names})
    pq.write_table(table, path)


def _arrow_type(rows: list[dict[str, Any]], name: str) -> Any:
    """A column's type from its values: an integer column that also holds floats is float."""
    import pyarrow as pa

    kinds = {type(r.get(name)) for r in rows} - {type(None)}
    if kinds and kinds <= {int, float}:
        return pa.float64() if float in kinds else pa.int64()
    return None  # pyarrow infers it (strings, bools, all null)


def _csv(rows: list[dict[str, Any]], names: list[str], path: Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=names, restval="")
        writer.writeheader()
        writer.writerows({k: ("" if v is None else repr(v) if isinstance(v, float) else v) for k, v in r.items()} for r in rows)


def read_table(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a Parquet file written by :func:`write_table`."""
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()
