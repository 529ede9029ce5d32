"""``trajscale sweep``: a grid over any settings of one run of a scenario, the Pareto front of
travel time against an error, resumable (results are appended as they finish).

The grid is iterated, never held whole; a large one says how long it will take before it starts.
"""

from __future__ import annotations

import argparse
import bisect
import itertools
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Iterable, Iterator

from tqdm import tqdm

from trajscale import backends, files, options, stretched
from trajscale import scenario as scenarios
from trajscale.backends import Backend
from trajscale.batch import threads_for
from trajscale.extras import require
from trajscale.results import settings_columns, write_table
from trajscale import journal
from trajscale.locks import folder_lock
from trajscale.output import dumps, open_folder, write_atomic
from trajscale.scenario import ScenarioError

#: Grids with more runs than this print an estimate of their duration first.
LARGE_GRID = 10_000
#: At most this many runs are drawn in the plot (besides the front).
PLOTTED = 20_000
METRICS = options.METRICS
#: The file of a sweep's folder that records its problem (the run and its resolved settings).
PROBLEM = "problem.json"


class SweepError(ScenarioError):
    """A sweep's options or its results file are invalid; the message names which."""


def _error(key: str, message: str) -> SweepError:
    error = SweepError(options.one_line(f"--grid {key}: {message}"))
    error.field, error.file = key, "--grid"
    return error


def parse_grid(specs: Iterable[str]) -> dict[str, list[Any]]:
    """``KEY=v1,v2,...`` or ``KEY=lo:hi:n`` (n values evenly spaced; ``lo:hi:n:log`` geometrically,
    :mod:`trajscale.options`) → values per key. A key is a key path of the scenario or a key of
    ``[scaler]``; ``none`` removes a key (e.g. ``rate_slew=none,2``). The values are checked
    against the scenario by :func:`run`."""
    grid: dict[str, list[Any]] = {}
    for spec in specs:
        key, sep, text = spec.partition("=")
        key = key.strip()
        if not sep or not text or not key:
            raise SweepError(f"--grid {spec!r}: expected KEY=v1,v2 or KEY=lo:hi:n")
        if key in grid:
            raise _error(key, "is given twice")
        grid[key] = _values(key, text)
    if not grid:
        raise SweepError("--grid: give at least one KEY=values")
    return grid


def _values(key: str, text: str) -> list[Any]:
    if not options.is_range(text):
        return [options.scalar(v.strip()) for v in text.split(",")]
    try:
        r = options.parse_range(text)
    except ValueError as err:
        raise _error(key, str(err)) from None
    if r.count is None:
        raise _error(key, f"range {text!r} needs a count: lo:hi:n (a sweep runs every value)")
    return r.values()


def size(grid: dict[str, list[Any]]) -> int:
    """Number of combinations of the grid."""
    return math.prod(len(v) for v in grid.values())


def combinations(grid: dict[str, list[Any]]) -> Iterator[dict[str, Any]]:
    """Every combination of the grid's values, lazily."""
    keys = list(grid)
    return (dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys)))


def check_grid(loaded: scenarios.Scenario, run_name: str, grid: dict[str, list[Any]]) -> None:
    """Each value of each key against the scenario's schema (one key at a time, the other keys at
    their first value, since some keys go together, such as ``rate_accel`` and ``rate_jerk``); the
    error names the key."""
    for key, rows in _one_key_rows(grid):
        try:
            loaded.check(run_name, rows)
        except ScenarioError as err:
            raise _error(key, str(err).removeprefix(f"{loaded.source}: ")) from None


def _one_key_rows(grid: dict[str, list[Any]]) -> Iterator[tuple[str, list[dict[str, Any]]]]:
    """Each key of ``grid`` with its rows: one per value, the other keys at their first value."""
    first = {key: values[0] for key, values in grid.items() if values}
    for key, values in grid.items():
        yield key, [{**first, key: v} for v in values]


def _key(params: dict[str, Any]) -> str:
    return json.dumps(params, sort_keys=True)


def run(
    scenario_path: str | scenarios.Scenario,
    grid: dict[str, list[Any]],
    out: str | Path,
    *,
    run_name: str | None = None,
    metric: str = options.DEFAULT_METRIC,
    threads: int = 0,
    progress: bool = True,
    echo: bool = True,
    force: bool = False,
    backend: Backend | None = None,
    fail_fast: bool = False,
) -> list[dict[str, Any]]:
    """Runs the grid on ``run_name`` (default: the scenario's first error-based run) on
    ``backend`` (default: local, ``threads`` threads), appending each finished chunk, in order,
    to ``OUT/results.jsonl``; runs already there are skipped (resume). A grid point whose run
    fails is recorded with ``status`` ``failed`` and its ``error``; with ``fail_fast`` the sweep
    stops after the chunk that holds the first. Writes every result with all its settings
    (``results.parquet``, ``results.csv``), the Pareto front of travel time against ``metric``
    with each front point's stretched twin (``pareto.csv``), the stretched curve
    (``stretched.csv``) and both in ``pareto.png`` at the end, and returns every result. The
    default metric leaves out the first half of the motion, where a robot that starts off the
    path has the same large error under every setting."""
    require("pyarrow", "sweep", "trajscale sweep")
    threads = threads_for(threads)
    backend = backend or Backend(threads=threads)
    loaded = scenario_path if isinstance(scenario_path, scenarios.Scenario) else scenarios.load(scenario_path)
    base_name = run_name or next((n for n in loaded.runs if stretched.error_based(loaded, n)), None)
    if base_name is None:
        raise SweepError(f"{loaded.source}: runs: has no error-based run to sweep; name one with --run")
    loaded.timing(base_name)  # a ScenarioError if there is no such run
    check_grid(loaded, base_name, grid)
    folder = open_folder(out, force=force, command="sweep")
    with folder_lock(folder, "sweep"):
        return _run_locked(loaded, base_name, grid, folder, out, metric, threads, progress, echo, backend, fail_fast)


def _run_locked(loaded: scenarios.Scenario, base_name: str, grid: dict[str, list[Any]], folder: Path, out: str | Path, metric: str, threads: int, progress: bool, echo: bool, backend: Backend, fail_fast: bool) -> list[dict[str, Any]]:
    """:func:`run` once the output folder is locked."""
    results_path = folder / "results.jsonl"
    check_problem(folder / PROBLEM, problem(loaded, base_name, grid), results_path)
    done = {_key(r["params"]) for r in read_results(results_path)}
    total = size(grid)
    todo = total - sum(1 for p in combinations(grid) if _key(p) in done) if done else total
    if todo > LARGE_GRID:
        print(estimate(loaded, base_name, todo, threads), flush=True)
    pending = (p for p in combinations(grid) if _key(p) not in done)
    with tqdm(total=todo, desc="sweep", unit="run", disable=not progress, leave=False) as bar:
        chunk: list[dict[str, Any]] = []
        for part in backends.evaluate_chunks(loaded, base_name, _recording(pending, chunk), backend=backend, count=todo):
            with open(results_path, "a") as f:
                for params, summary in zip(chunk[: len(part)], part):
                    f.write(dumps({"params": params, **stretched.with_status(summary)}) + "\n")
            del chunk[: len(part)]
            bar.update(len(part))
            if fail_fast and any("error" in r for r in part):
                break
    results = list(read_results(results_path))
    base = settings_columns(scenarios.settings(loaded, base_name))
    write_table([{**base, **settings_columns(r["params"]), **{k: v for k, v in r.items() if k != "params"}} for r in results], folder / "results")
    front, curve = _write_front(results, folder, metric, loaded, base_name, backend)
    if echo:
        unit = loaded.unit(base_name)
        print(f"{len(results)} runs ({todo} new) of {loaded.name}/{base_name}; Pareto front ({len(front)} runs), beside the plan stretched to the same time:")
        for r in front:
            twin = r["stretched"].get(metric)
            beside = f"stretched {twin:7.3f}" if twin is not None else f"stretched {r['stretched']['status']}"
            print(f"  travel {r['travel_time']:7.3f} s  {metric} {r[metric]:7.3f} {unit}  {beside}  {r['params']}")
        print(f"wrote {out}/ (results.jsonl, results.parquet, results.csv, pareto.csv, stretched.csv, pareto.png)")
    return results


def failures(results: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """The results whose run failed."""
    return [r for r in results if "error" in r]


def _recording(params: Iterator[dict[str, Any]], seen: list[dict[str, Any]]) -> Iterator[dict[str, Any]]:
    """Yields ``params`` and keeps those not yet written in ``seen`` (to pair them with results)."""
    for p in params:
        seen.append(p)
        yield p


def estimate(loaded: scenarios.Scenario, run_name: str, count: int, threads: int) -> str:
    """How long ``count`` runs take, from the time of one run of ``run_name`` as it is."""
    start = time.perf_counter()
    loaded.evaluate(run_name, [{}], None, 1)
    one = time.perf_counter() - start
    seconds = count * one / threads
    for unit, length in (("days", 86400), ("hours", 3600), ("minutes", 60), ("seconds", 1)):
        if seconds >= length or unit == "seconds":
            return f"sweep: {count} runs, about {seconds / length:.1f} {unit} on {threads} threads ({one * 1e3:.1f} ms per run); Ctrl-C stops, and the same command resumes"
    return ""


def problem(loaded: scenarios.Scenario, run_name: str, grid: dict[str, list[Any]] | None = None) -> dict[str, Any]:
    """What a resumed sweep must share with the one in its folder: the run, its resolved settings,
    the contents of the files they name (:func:`trajscale.files.inputs`) and of those the grid's
    values name (``grid_files``, :func:`trajscale.files.named`: each value at the other keys'
    first, as :func:`check_grid` checks them)."""
    rows = (row for _, key_rows in _one_key_rows(grid or {}) for row in key_rows)
    return {"run": run_name, "settings": scenarios.settings(loaded, run_name), "files": files.inputs(loaded, run_name), "grid_files": files.named(loaded, run_name, rows)}


def check_problem(path: Path, problem: dict[str, Any], results: Path) -> None:
    """Refuses to add to ``results`` if they are of another problem than ``problem`` (as in
    ``path``, see :func:`problem`); records ``problem`` in ``path`` otherwise. A file the grid
    names is compared if both name it; one only this grid names is added to the record (a grid
    may grow between runs)."""
    wanted = json.loads(dumps(problem))
    if path.is_file():
        try:
            stored = json.loads(path.read_text(encoding="utf-8"))
        except ValueError:
            stored = None
        if isinstance(stored, dict):
            stored.setdefault("files", {})  # written before files were recorded: a scenario without files
            stored.setdefault("grid_files", {})  # written before the grid's files were recorded
        if not _same(stored, wanted):
            raise SweepError(f"--out {path.parent}: holds a sweep of another problem ({_difference(stored, wanted)}); use another --out")
        if wanted["grid_files"].keys() - stored["grid_files"].keys():
            write_atomic(path, dumps({**wanted, "grid_files": {**stored["grid_files"], **wanted["grid_files"]}}, indent=1) + "\n")
    elif results.is_file() and results.stat().st_size > 0:
        raise SweepError(f"--out {path.parent}: holds results of an unknown problem (no {PROBLEM}); use another --out")
    else:
        write_atomic(path, dumps(problem, indent=1) + "\n")


def _same(stored: Any, wanted: dict[str, Any]) -> bool:
    """Whether a stored problem is ``wanted``: equal but for ``grid_files``, which need only agree
    on the files both name."""
    if not isinstance(stored, dict) or not isinstance(stored.get("grid_files"), dict):
        return False
    before, now = _common(stored["grid_files"], wanted["grid_files"])
    return before == now and {**stored, "grid_files": {}} == {**wanted, "grid_files": {}}


def _common(before: dict[str, str], now: dict[str, str]) -> tuple[dict[str, str], dict[str, str]]:
    """Both records of files, each restricted to the files both name."""
    keys = before.keys() & now.keys()
    return {k: before[k] for k in keys}, {k: now[k] for k in keys}


def _difference(stored: Any, wanted: dict[str, Any]) -> str:
    """What differs between a stored problem and the wanted one, for the refusal."""
    if not isinstance(stored, dict):
        return f"{PROBLEM} is not readable"
    if stored.get("run") != wanted["run"]:
        return f"the run ({stored.get('run')} here) differs from the scenario's"
    settings = stored.get("settings") if isinstance(stored.get("settings"), dict) else {}
    differ = sorted(k for k in wanted["settings"] if settings.get(k) != wanted["settings"][k])
    if differ or settings != wanted["settings"]:
        return f"settings ({', '.join(differ) or 'all'}) differ from the scenario's"
    before = stored.get("files") if isinstance(stored.get("files"), dict) else {}
    if before != wanted["files"]:
        return files.changed(before, wanted["files"])
    grid = stored.get("grid_files") if isinstance(stored.get("grid_files"), dict) else {}
    return files.changed(*_common(grid, wanted["grid_files"]))


def read_results(path: Path) -> list[dict[str, Any]]:
    """The results written so far. A last line cut short by an interruption is removed from the
    file (its run is done again); any other line that is not a result is an error naming it."""
    if not path.exists():
        return []
    journal.repair(path)
    data = path.read_bytes()
    rows = []
    for number, line in enumerate(data.decode("utf-8", errors="replace").splitlines(), 1):
        try:
            row = json.loads(line)
            if not _is_result(row):
                raise ValueError("not a result")
        except ValueError:
            raise SweepError(f"{path}: line {number}: is not a sweep result; remove the line (or the file) to run it again") from None
        rows.append(row)
    return rows


def _is_result(row: Any) -> bool:
    """Whether a line of ``results.jsonl`` is a sweep's result: its ``params``, then an ``error``
    (a failed run) or ``finished``, the travel time and every metric (numbers, or None)."""
    if not isinstance(row, dict) or not isinstance(row.get("params"), dict):
        return False
    if "error" in row:
        return isinstance(row["error"], str)
    numbers = [row.get(k, "missing") for k in ("travel_time", *METRICS)]
    return isinstance(row.get("finished"), bool) and all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in numbers)


class Front:
    """The Pareto front of points ``(x, y)`` (both minimized), kept as points arrive: sorted by
    ``x`` with ``y`` strictly falling."""

    def __init__(self) -> None:
        self.xs: list[float] = []
        self.ys: list[float] = []
        self.items: list[Any] = []

    def add(self, x: float, y: float, item: Any) -> None:
        """Adds a point unless a point of the front is at least as good in both."""
        i = bisect.bisect_right(self.xs, x)
        if i > 0 and self.ys[i - 1] <= y:
            return
        j = i
        while j < len(self.xs) and self.ys[j] >= y:
            j += 1
        self.xs[i:j], self.ys[i:j], self.items[i:j] = [x], [y], [item]


def pareto_front(results: Iterable[dict[str, Any]], x: str = "travel_time", y: str = "max_error") -> list[dict[str, Any]]:
    """The finished runs no other run beats in both ``x`` and ``y`` (both minimized), sorted by ``x``."""
    front = Front()
    for r in results:
        if "error" not in r and r.get("finished") and r.get(x) is not None and r.get(y) is not None:
            front.add(r[x], r[y], r)
    return front.items


def _write_front(results: list[dict[str, Any]], out: Path, metric: str, loaded: scenarios.Scenario, run: str, backend: Backend) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Writes ``pareto.csv`` (the front, each point with its stretched twin's ``metric``),
    ``stretched.csv`` (the stretched curve over the results' travel times) and ``pareto.png``;
    returns the front (each point with its ``stretched`` twin) and the curve."""
    import csv

    front = pareto_front(results, y=metric)
    for r, twin in zip(front, stretched.twins(loaded, run, [r["params"] for r in front], front, backend=backend)):
        r["stretched"] = twin
    times = [r["travel_time"] for r in results if "error" not in r and r.get("finished") and r.get("travel_time") is not None]
    curve = stretched.curve(loaded, run, min(times), max(times), metric=metric, backend=backend) if times else []
    keys = sorted({k for r in front for k in r["params"]})
    with open(out / "pareto.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["travel_time", *METRICS, f"stretched_{metric}", *keys])
        for r in front:
            writer.writerow([r["travel_time"], *(r[m] for m in METRICS), r["stretched"].get(metric), *(r["params"].get(k) for k in keys)])
    with open(out / "stretched.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["duration", "travel_time", metric])
        writer.writerows([c["duration"], c["travel_time"], c[metric]] for c in curve)
    ok = [r for r in itertools.islice((r for r in results if "error" not in r and r.get(metric) is not None), PLOTTED)]
    figure(ok, front, curve, metric, loaded.unit(run), out / "pareto.png")
    return front, curve


def figure(runs: list[dict[str, Any]], front: list[dict[str, Any]], curve: list[dict[str, Any]], metric: str, unit: str, path: Path, *, title: str = "") -> None:
    """``metric`` against travel time: the runs, their Pareto front, and the stretched curve (the
    plan retimed uniformly, no feedback) with each front point's twin."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    ax.scatter([r["travel_time"] for r in runs], [r[metric] for r in runs], s=6, alpha=0.4, label="runs")
    ax.plot([r["travel_time"] for r in front], [r[metric] for r in front], "-o", color="tab:red", ms=4, label="Pareto front")
    drawn = [c for c in curve if c[metric] is not None]
    ax.plot([c["travel_time"] for c in drawn], [c[metric] for c in drawn], "--", color="0.3", label="the plan stretched (no feedback)")
    twins = [(r["travel_time"], r["stretched"][metric]) for r in front if r.get("stretched", {}).get(metric) is not None]
    if twins:
        ax.plot(*zip(*twins), "x", color="0.3", ms=6, label="stretched to each front point's time")
    ax.set_xlabel("travel time [s]")
    ax.set_ylabel(f"{metric} [{unit}]")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``trajscale sweep``."""
    parser = sub.add_parser("sweep", help="grid over a run's settings; results, Pareto front beside the stretched plan, plot (resumable)")
    parser.add_argument("scenario", help=f"a scenario TOML file, or a shipped one ({', '.join(scenarios.builtin_names())})")
    from trajscale._core import SCALER_KEYS

    keys = ", ".join(SCALER_KEYS)
    parser.add_argument("--grid", action="append", required=True, metavar="KEY=VALUES", help=f"t_check=0.02,0.05, e1=0.1:1:10 (lo:hi:n, n values; lo:hi:n:log geometric), plant.payload.mass=0,1 (repeatable); KEY is a key path of the scenario or one of {keys}")
    parser.add_argument("--run", dest="run_name", help="which run to vary [default: its first error-based run]")
    options.add_metric(parser, "error axis of the Pareto front")
    options.add_out(parser, default=None, resumed="results.jsonl")
    options.add_fail_fast(parser, "grid point")
    options.add_threads(parser)
    options.add_backend(parser)
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    """``trajscale sweep``: 0 done, 1 if a grid point failed (the count printed last)."""
    grid = parse_grid(args.grid)
    results = run(args.scenario, grid, args.out, run_name=args.run_name, metric=args.metric, progress=not args.no_progress, force=args.force, backend=backends.from_args(args), fail_fast=args.fail_fast)
    failed = failures(results)
    for r in failed[:20]:
        print(f"trajscale sweep: failed: {r['params']}: {r['error']}", file=sys.stderr)
    if failed:
        print(f"trajscale sweep: {options.failures_line(len(failed), len(results), 'grid points')}", file=sys.stderr)
    return 1 if failed else 0
