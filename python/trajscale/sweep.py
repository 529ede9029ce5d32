"""``trajscale sweep``: a grid over the scaler's parameters on one run of a scenario, the Pareto
front of travel time against largest error, resumable (results are appended as they finish)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from trajscale import scenario as scenarios
from trajscale.backends import Backend
from trajscale.batch import run_batch
from trajscale.results import write_table
from trajscale.scenario import RUN_SCHEMA, ScenarioError

#: Parameters a sweep may vary.
SWEEPABLE = ("t_check", "e1", "e2", "speedup", "slowdown", "mode", "rate_slew", "e_ok", "min_factor", "max_factor", "initial_check", "policy")


def parse_grid(specs: Iterable[str]) -> dict[str, list[Any]]:
    """``KEY=v1,v2,...`` or ``KEY=lo:hi:n`` (n values, evenly spaced) → values per key.
    ``none`` is a value of ``rate_slew`` (no slew limit)."""
    grid: dict[str, list[Any]] = {}
    for spec in specs:
        key, sep, text = spec.partition("=")
        if not sep or not text:
            raise ScenarioError(f"--grid `{spec}`: expected KEY=v1,v2 or KEY=lo:hi:n")
        if key not in SWEEPABLE:
            raise _error(key, f"cannot be swept (choose from {', '.join(SWEEPABLE)})")
        grid[key] = _values(key, text)
    if not grid:
        raise ScenarioError("--grid: give at least one KEY=values")
    return grid


def _values(key: str, text: str) -> list[Any]:
    if text.count(":") == 2:
        lo, hi, n = text.split(":")
        try:
            values: list[Any] = [float(v) for v in np.linspace(float(lo), float(hi), int(n))]
        except ValueError:
            raise _error(key, f"range `{text}` must be lo:hi:n with numbers") from None
    else:
        values = [_scalar(key, v.strip()) for v in text.split(",")]
    for v in values:
        if v is not None and (message := RUN_SCHEMA[key](v)):
            raise _error(key, f"value {v!r} {message}")
    return values


def _scalar(key: str, text: str) -> Any:
    if key == "rate_slew" and text.lower() == "none":
        return None
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    try:
        return float(text)
    except ValueError:
        return text


def _error(key: str, message: str) -> ScenarioError:
    error = ScenarioError(f"--grid `{key}` {message}")
    error.field = key
    return error


def combinations(grid: dict[str, list[Any]]) -> list[dict[str, Any]]:
    """Every combination of the grid's values."""
    keys = list(grid)
    return [dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))]


def _key(params: dict[str, Any]) -> str:
    return json.dumps(params, sort_keys=True)


def run(
    scenario_path: str,
    grid: dict[str, list[Any]],
    out: str | Path,
    *,
    run_name: str | None = None,
    metric: str = "max_error_2nd_half",
    threads: int = 0,
    progress: bool = True,
    echo: bool = True,
    backend: Backend | None = None,
) -> list[dict[str, Any]]:
    """Runs the grid on ``run_name`` (default: the scenario's first scaled run) on ``backend``
    (default: local, ``threads`` threads), appending each finished chunk, in order, to
    ``OUT/results.jsonl``; runs already there are skipped (resume). Writes every result with all
    its settings (``results.parquet``, ``results.csv``) and the Pareto front of travel time
    against ``metric`` (``pareto.csv``, ``pareto.png``) at the end.
    The default metric leaves out the first half of the motion, where a robot that starts off
    the path has the same large error under every setting."""
    loaded = scenarios.load(scenario_path)
    base_name = run_name or next((n for n, s in loaded.runs.items() if s.get("timing") in ("error", "nearest")), None)
    if base_name not in loaded.runs:
        raise _error("run", f"{base_name!r} is not a scaled run of {loaded.source}")
    base = loaded.runs[base_name]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results_path = out / "results.jsonl"
    _end_last_line(results_path)
    done = {_key(r["params"]): r for r in _read_results(results_path)}
    todo = [p for p in combinations(grid) if _key(p) not in done]

    def save(start: int, summaries: list[dict[str, Any]]) -> None:
        with open(results_path, "a") as f:
            for params, summary in zip(todo[start : start + len(summaries)], summaries):
                f.write(json.dumps({"params": params, **summary}) + "\n")

    if todo:
        run_batch([{**base, **p} for p in todo], threads=threads, progress=progress, desc="sweep", on_chunk=save, backend=backend)
    results = list(_read_results(results_path))
    write_table([{**base, **r["params"], **{k: v for k, v in r.items() if k != "params"}} for r in results], out / "results")
    front = pareto_front(results, y=metric)
    _write_front(front, out, metric)
    if echo:
        print(f"{len(results)} runs ({len(todo)} new) of {loaded.name}/{base_name}; Pareto front ({len(front)} runs):")
        for r in front:
            print(f"  travel {r['travel_time']:7.3f} s  {metric} {r[metric]:7.3f} %  {r['params']}")
        print(f"wrote {out}/ (results.jsonl, results.parquet, results.csv, pareto.csv, pareto.png)")
    return results


def _end_last_line(path: Path) -> None:
    """Terminates a line an interruption cut short, so that new results start on their own line."""
    if path.exists() and path.stat().st_size:
        with open(path, "rb+") as f:
            f.seek(-1, 2)
            if f.read(1) != b"\n":
                f.write(b"\n")


def _read_results(path: Path) -> Iterable[dict[str, Any]]:
    if not path.exists():
        return []
    rows = []
    for line in path.read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:  # a line cut short by an interruption: run it again
            continue
    return rows


def pareto_front(results: list[dict[str, Any]], x: str = "travel_time", y: str = "max_error") -> list[dict[str, Any]]:
    """The runs no other run beats in both ``x`` and ``y`` (both minimized), sorted by ``x``."""
    ok = sorted((r for r in results if "error" not in r and r.get("finished")), key=lambda r: (r[x], r[y]))
    front, best = [], np.inf
    for r in ok:
        if r[y] < best:
            front.append(r)
            best = r[y]
    return front


def _write_front(front: list[dict[str, Any]], out: Path, metric: str) -> None:
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = sorted({k for r in front for k in r["params"]})
    with open(out / "pareto.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["travel_time", "max_error", "max_error_2nd_half", "rms_error", *keys])
        for r in front:
            writer.writerow([r["travel_time"], r["max_error"], r["max_error_2nd_half"], r["rms_error"], *(r["params"].get(k) for k in keys)])
    results = list(_read_results(out / "results.jsonl"))
    fig, ax = plt.subplots(figsize=(7, 5))
    ok = [r for r in results if "error" not in r]
    ax.scatter([r["travel_time"] for r in ok], [r[metric] for r in ok], s=6, alpha=0.4, label="all runs")
    ax.plot([r["travel_time"] for r in front], [r[metric] for r in front], "-o", color="tab:red", ms=4, label="Pareto front")
    ax.set_xlabel("travel time [s]")
    ax.set_ylabel(f"{metric} [% of R]")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "pareto.png", dpi=120)
    plt.close(fig)
