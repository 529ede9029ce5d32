"""``trajscale compare``: every run (method) of a scenario over a grid of what the user does not
know: payload [kg], viscous friction of the revolute joints and the real torque limits."""

from __future__ import annotations

import argparse
import csv
import itertools
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from tqdm import tqdm

from trajscale import scenario as scenarios
from trajscale.batch import threads_argument
from trajscale.output import AtomicDir, add_out_arguments, check_target, dumps

#: The default grid of unknowns.
PAYLOADS = (0.0, 0.5, 1.0)  # kg
FRICTIONS = (0.0, 1.5, 3.0)  # viscous friction of each revolute joint [N·m·s/rad]
LIMIT_SCALES = (1.0, 0.8, 0.6)  # real limits / nominal
UNKNOWNS = ("payload", "friction", "limit_scale")
ROW_KEYS = ("method", *UNKNOWNS, "travel_time", "max_error_2nd_half", "max_error", "rms_error", "unit", "saturation_time", "path_length", "finished")


def grid(payloads: Sequence[float] = PAYLOADS, frictions: Sequence[float] = FRICTIONS, limit_scales: Sequence[float] = LIMIT_SCALES) -> list[dict[str, float]]:
    """Every combination of the unknowns, as overrides."""
    return [dict(zip(UNKNOWNS, p)) for p in itertools.product(payloads, frictions, limit_scales)]


def run(
    scenario: str | scenarios.Scenario = "paper_compare",
    out: str | Path = "out/compare",
    *,
    payloads: Sequence[float] = PAYLOADS,
    frictions: Sequence[float] = FRICTIONS,
    limit_scales: Sequence[float] = LIMIT_SCALES,
    threads: int = 0,
    progress: bool = True,
    figures: bool = True,
    echo: bool = True,
    force: bool = False,
) -> list[dict[str, Any]]:
    """Simulates every run of ``scenario`` at every grid point; writes compare.csv,
    compare.json and compare.png into ``out``; returns the rows."""
    check_target(out, force=force)
    loaded = scenario if isinstance(scenario, scenarios.Scenario) else scenarios.load(scenario)
    points = grid(payloads, frictions, limit_scales)
    rows = []
    with tqdm(total=len(points) * len(loaded.runs), desc="compare", unit="run", disable=not progress, leave=False) as bar:
        for method in loaded.runs:
            for part in scenarios.evaluate_chunks(loaded, method, [{}], points, threads=threads, chunk=len(points)):
                rows += [_row(loaded, method, point, s) for point, s in zip(points, part)]
                bar.update(len(part))
    with AtomicDir(out, force=force, command="compare") as tmp:
        with open(tmp / "compare.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=ROW_KEYS)
            writer.writeheader()
            writer.writerows(rows)
        (tmp / "compare.json").write_text(dumps(rows, indent=1) + "\n")
        if figures:
            figure(rows, _own_values(loaded), tmp / "compare.png", title=loaded.name)
    if echo:
        print(format_table(rows))
        print(f"\nwrote {out}/ (compare.csv, compare.json{', compare.png' if figures else ''})")
    return rows


def _row(loaded: scenarios.Scenario, method: str, point: dict[str, float], summary: dict[str, Any]) -> dict[str, Any]:
    if "error" in summary:
        where = ", ".join(f"{k}={v:g}" for k, v in point.items())
        raise scenarios.ScenarioError(f"{method} at {where}: {summary['error']}")
    return {"method": method, **point, **{k: summary[k] for k in ROW_KEYS[4:] if k != "unit"}, "unit": loaded.unit(method)}


def _own_values(loaded: scenarios.Scenario) -> dict[str, float]:
    """The scenario's own values of the unknowns (those of its first run)."""
    settings = scenarios.settings(loaded, loaded.runs[0])
    _, _, _, revolute = loaded.robot(loaded.runs[0])
    plant = settings["plant"]
    viscous = plant.get("friction", {}).get("viscous") or [0.0] * len(revolute)
    friction = max((b for b, r in zip(viscous, revolute) if r), default=0.0)
    return {"payload": plant["payload"]["mass"], "friction": friction, "limit_scale": plant["limit_scale"]}


def figure(rows: list[dict[str, Any]], own: dict[str, float], path: Path, title: str = "") -> None:
    """Travel time against the 2nd-half error, one panel per unknown (the others at the
    scenario's own values when in the grid, else their first)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    methods = list(dict.fromkeys(r["method"] for r in rows))
    values = {k: sorted({r[k] for r in rows}) for k in UNKNOWNS}
    baseline = {k: own[k] if own[k] in values[k] else rows[0][k] for k in UNKNOWNS}
    labels = {"payload": "payload [kg]", "friction": "viscous friction [N·m·s/rad]", "limit_scale": "real limits / nominal"}
    unit = rows[0]["unit"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), sharey=True)
    colors = dict(zip(methods, plt.cm.tab10(np.arange(len(methods)) % 10)))
    for ax, unknown in zip(axes, UNKNOWNS):
        for method in methods:
            picked = [r for r in rows if r["method"] == method and all(r[k] == v for k, v in baseline.items() if k != unknown)]
            picked.sort(key=lambda r: r[unknown])
            x = [r["max_error_2nd_half"] for r in picked]
            y = [r["travel_time"] for r in picked]
            ax.plot(x, y, "-o", color=colors[method], label=method, ms=4)
            ax.annotate(f"{picked[-1][unknown]:g}", (x[-1], y[-1]), fontsize=7, color=colors[method])
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel(f"largest error, 2nd half of the motion [{unit}]")
        others = ", ".join(f"{k}={v:g}" for k, v in baseline.items() if k != unknown)
        ax.set_title(f"{title}: varying {labels[unknown]}\n(others: {others})", fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("travel time [s]")
    axes[-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def format_table(rows: list[dict[str, Any]]) -> str:
    """Per method: mean and worst travel time and 2nd-half error over the grid, saturation."""
    unit = rows[0]["unit"] if rows else "%"
    lines = [f"{'method':15} {'travel mean':>11} {'travel max':>10} {'err2 mean':>10} {'err2 max':>9} {'sat mean [s]':>12} {'finished':>8}   (errors in {unit})"]
    for method in dict.fromkeys(r["method"] for r in rows):
        picked = [r for r in rows if r["method"] == method]
        travel = np.array([r["travel_time"] for r in picked], dtype=float)
        err = np.array([r["max_error_2nd_half"] for r in picked], dtype=float)
        sat = np.array([r["saturation_time"] for r in picked], dtype=float)
        done = sum(r["finished"] for r in picked)
        lines.append(f"{method:15} {travel.mean():11.3f} {travel.max():10.3f} {err.mean():10.2f} {err.max():9.2f} {sat.mean():12.3f} {done:5d}/{len(picked)}")
    return "\n".join(lines)


def _values(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected numbers separated by commas, e.g. 0,0.5,1") from None
    if not values or not all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"{text!r}: expected finite numbers")
    return values


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``trajscale compare``."""
    parser = sub.add_parser("compare", help="every run (method) of a scenario over payload, friction and torque-limit unknowns")
    parser.add_argument("scenario", nargs="?", default="paper_compare", help="a scenario TOML file or a shipped one [default: paper_compare]")
    add_out_arguments(parser, default="out/compare")
    parser.add_argument("--payload", type=_values, default=list(PAYLOADS), metavar="KG,...", help=f"payloads [kg] [default: {','.join(map(str, PAYLOADS))}]")
    parser.add_argument("--friction", type=_values, default=list(FRICTIONS), metavar="B,...", help=f"viscous friction of every revolute joint [N·m·s/rad] [default: {','.join(map(str, FRICTIONS))}]")
    parser.add_argument("--limit-scale", type=_values, default=list(LIMIT_SCALES), metavar="K,...", help=f"real torque limits / nominal [default: {','.join(map(str, LIMIT_SCALES))}]")
    parser.add_argument("--threads", type=threads_argument, default=0, help="worker threads (0: every core; more are capped)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    run(args.scenario, args.out, payloads=args.payload, frictions=args.friction, limit_scales=args.limit_scale, threads=args.threads, progress=not args.no_progress, force=args.force)
    return 0
