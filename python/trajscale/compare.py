"""``trajscale compare``: every run of a scenario over a grid of what the user does not
know (the scenario's ``[unknowns]``: payload [kg], viscous friction of the revolute joints, the real
torque limits), each error-based run beside its stretched twin (the plan retimed uniformly to
the same travel time at the same grid point). A run or point that fails is a row with its
error; the others still run."""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from tqdm import tqdm

from trajscale import backends, options, stretched, unknowns
from trajscale import scenario as scenarios
from trajscale.backends import Backend
from trajscale.output import AtomicDir, check_target, dumps

UNKNOWNS = unknowns.NAMES
FIGURES = ("travel_time", "max_error_2nd_half", "max_error", "rms_error", "unit", "saturation_time", "path_length", "finished")
ROW_KEYS = ("run", "status", *UNKNOWNS, *FIGURES, "error")


def run(
    scenario: str | scenarios.Scenario = "paper_compare",
    out: str | Path = "out/compare",
    *,
    payloads: Sequence[float] | None = None,
    frictions: Sequence[float] | None = None,
    limit_scales: Sequence[float] | None = None,
    metric: str = options.DEFAULT_METRIC,
    threads: int = 0,
    backend: Backend | None = None,
    fail_fast: bool = False,
    progress: bool = True,
    figures: bool = True,
    echo: bool = True,
    force: bool = False,
) -> list[dict[str, Any]]:
    """Simulates every run of ``scenario`` (and the stretched twin of each error-based one) at
    every grid point on ``backend`` (default: local, ``threads`` threads); writes compare.csv,
    compare.json and compare.png into ``out``; returns the rows (``status`` ``ok``, ``failed``
    with its ``error``, or ``skipped`` for the twin of a failed run). With ``fail_fast`` the
    runs after the first failure are not run."""
    check_target(out, force=force)
    loaded = scenario if isinstance(scenario, scenarios.Scenario) else scenarios.load(scenario)
    points = unknowns.grid(unknowns.of_scenario(loaded, payloads, frictions, limit_scales))
    for run in loaded.runs:  # a bad setting or unknown is the user's mistake: refused before any run
        loaded.check(run, points)
    backend = backend or Backend(threads=threads)
    twins = sum(stretched.error_based(loaded, m) for m in loaded.runs)
    rows: list[dict[str, Any]] = []
    with tqdm(total=len(points) * (len(loaded.runs) + twins), desc="compare", unit="run", disable=not progress, leave=False) as bar:
        for run in loaded.runs:
            results = _results(loaded, run, points, backend)
            rows += [_row(loaded, run, p, r) for p, r in zip(points, results)]
            bar.update(len(points))
            if stretched.error_based(loaded, run):
                rows += [_row(loaded, stretched.name(run), p, r) for p, r in zip(points, stretched.twins(loaded, run, points, results, backend=backend))]
                bar.update(len(points))
            if fail_fast and any(r["status"] == "failed" for r in rows):
                break
    with AtomicDir(out, force=force, command="compare") as tmp:
        with open(tmp / "compare.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=ROW_KEYS, restval="")
            writer.writeheader()
            writer.writerows(rows)
        (tmp / "compare.json").write_text(dumps(rows, indent=1) + "\n")
        if figures and any(r["status"] == "ok" for r in rows):
            figure(rows, _own_values(loaded), tmp / "compare.png", title=loaded.name, metric=metric)
    if echo:
        print(format_table(rows, metric))
        print(f"\nwrote {out}/ (compare.csv, compare.json{', compare.png' if figures else ''})")
    return rows


def _results(loaded: scenarios.Scenario, run: str, points: list[dict[str, float]], backend: Backend) -> list[dict[str, Any]]:
    """The results of one run at every point; a run that cannot start (toppra finding no
    solution) fails at every point."""
    try:
        return [r for part in backends.evaluate_chunks(loaded, run, [{}], points, backend=backend, count=len(points)) for r in part]
    except scenarios.ScenarioError:
        raise  # a bad grid value: the user's mistake, not the run's
    except ValueError as err:
        return [{"error": str(err)} for _ in points]


def _row(loaded: scenarios.Scenario, run: str, point: dict[str, float], result: dict[str, Any]) -> dict[str, Any]:
    status = result.get("status") or ("failed" if "error" in result else "ok")
    base = run.removesuffix(stretched.SUFFIX)
    figures = {k: result.get(k) for k in FIGURES if k != "unit"}
    return {"run": run, "status": status, **point, **figures, "unit": loaded.unit(base), "error": result.get("error")}


def _own_values(loaded: scenarios.Scenario) -> dict[str, float]:
    """The scenario's own values of the unknowns (those of its first run)."""
    settings = scenarios.settings(loaded, loaded.runs[0])
    _, _, _, revolute = loaded.robot(loaded.runs[0])
    plant = settings["plant"]
    viscous = plant.get("friction", {}).get("viscous") or [0.0] * len(revolute)
    friction = max((b for b, r in zip(viscous, revolute) if r), default=0.0)
    return {"payload": plant["payload"]["mass"], "friction": friction, "limit_scale": plant["limit_scale"]}


def figure(rows: list[dict[str, Any]], own: dict[str, float], path: Path, title: str = "", metric: str = options.DEFAULT_METRIC) -> None:
    """Travel time against ``metric``, one panel per unknown of the grid (the others at the
    scenario's own values when in the grid, else their first); failed points are left out."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    ok = [r for r in rows if r["status"] == "ok"]
    runs = list(dict.fromkeys(r["run"] for r in ok))
    varied = [k for k in UNKNOWNS if k in rows[0]] or [None]
    values = {k: sorted({r[k] for r in rows}) for k in varied if k}
    baseline = {k: own[k] if own[k] in values[k] else rows[0][k] for k in values}
    unit = rows[0]["unit"]
    fig, axes = plt.subplots(1, len(varied), figsize=(5 * len(varied), 4.8), sharey=True, squeeze=False)
    bases = list(dict.fromkeys(m.removesuffix(stretched.SUFFIX) for m in runs))
    colors = dict(zip(bases, plt.cm.tab10(np.arange(len(bases)) % 10)))
    for ax, unknown in zip(axes[0], varied):
        for run in runs:
            picked = [r for r in ok if r["run"] == run and all(r[k] == v for k, v in baseline.items() if k != unknown)]
            picked = [r for r in picked if r.get(metric) is not None and r.get("travel_time") is not None]
            if not picked:
                continue
            picked.sort(key=lambda r: r[unknown] if unknown else 0)
            x = [r[metric] for r in picked]
            y = [r["travel_time"] for r in picked]
            twin = run.endswith(stretched.SUFFIX)
            color = colors[run.removesuffix(stretched.SUFFIX)]
            ax.plot(x, y, ":" if twin else "-", marker="x" if twin else "o", color=color, alpha=0.7 if twin else 1.0, label=run, ms=4)
            if unknown:
                ax.annotate(f"{picked[-1][unknown]:g}", (x[-1], y[-1]), fontsize=7, color=color)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel(f"{metric} [{unit if 'error' in metric else 's' if metric == 'saturation_time' else 'm'}]")
        others = ", ".join(f"{k}={v:g}" for k, v in baseline.items() if k != unknown)
        what = f"varying {unknowns.LABELS[unknown]}" if unknown else "the scenario as it is"
        ax.set_title(f"{title}: {what}\n(others: {others or '-'})", fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[0][0].set_ylabel("travel time [s]")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def format_table(rows: list[dict[str, Any]], metric: str = options.DEFAULT_METRIC) -> str:
    """Per run: mean and worst travel time and ``metric`` over the points that ran, mean
    saturation, and how many finished and failed."""
    unit = rows[0]["unit"] if rows else "%"
    short = {"max_error_2nd_half": "err2", "max_error": "err", "rms_error": "rms", "saturation_time": "sat", "path_length": "path"}[metric]
    width = max([15, *(len(r["run"]) for r in rows)])
    lines = [f"{'run':{width}} {'travel mean':>11} {'travel max':>10} {short + ' mean':>10} {short + ' max':>9} {'sat mean [s]':>12} {'finished':>8} {'failed':>6}   (errors in {unit})"]
    for run in dict.fromkeys(r["run"] for r in rows):
        mine = [r for r in rows if r["run"] == run]
        ok = [r for r in mine if r["status"] == "ok"]
        failed = sum(r["status"] == "failed" for r in mine)
        stats = [_mean_max(ok, "travel_time"), _mean_max(ok, metric), _mean_max(ok, "saturation_time")]
        (tm, tx), (em, ex), (sm, _) = stats
        done = sum(bool(r["finished"]) for r in ok)
        lines.append(f"{run:{width}} {tm:11.3f} {tx:10.3f} {em:10.2f} {ex:9.2f} {sm:12.3f} {done:5d}/{len(mine)} {failed:6d}")
    return "\n".join(lines)


def _mean_max(rows: list[dict[str, Any]], key: str) -> tuple[float, float]:
    values = np.array([np.nan if r.get(key) is None else r[key] for r in rows], dtype=float)
    if not len(values) or np.isnan(values).all():
        return np.nan, np.nan
    return float(np.nanmean(values)), float(np.nanmax(values))


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``trajscale compare``."""
    parser = sub.add_parser("compare", help="every run of a scenario, and the stretched twin of each error-based one, over the scenario's [unknowns]")
    parser.add_argument("scenario", nargs="?", default="paper_compare", help="a scenario TOML file or a shipped one [default: paper_compare]")
    options.add_out(parser, default="out/compare")
    options.add_unknowns(parser, "the grid")
    options.add_metric(parser, "the error the table and figure show")
    options.add_fail_fast(parser)
    options.add_threads(parser)
    options.add_backend(parser)
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    rows = run(args.scenario, args.out, payloads=args.payload, frictions=args.friction, limit_scales=args.limit_scale, metric=args.metric, backend=backends.from_args(args), fail_fast=args.fail_fast, progress=not args.no_progress, force=args.force)
    failed = [r for r in rows if r["status"] == "failed"]
    for r in failed[:20]:
        where = ", ".join(f"{k}={r[k]:g}" for k in UNKNOWNS if k in r)
        print(f"trajscale compare: failed: {r['run']} at {where or 'the scenario as it is'}: {r['error']}", file=sys.stderr)
    if failed:
        print(f"trajscale compare: {options.failures_line(len(failed), len(rows))}", file=sys.stderr)
    return 1 if failed else 0
