"""``trajscale compare``: every time-scaling method on the paper's task over a grid of what the
user does not know (payload, revolute friction, real torque limits)."""

from __future__ import annotations

import csv
import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np

from trajscale import baselines
from trajscale.batch import run_batch
from trajscale.reproduce import write_atomically
from trajscale.robots import PositioningTool, paper_task

#: The unknowns and their values.
PAYLOADS = (0.0, 0.5, 1.0)  # kg
FRICTIONS = (0.0, 1.5, 3.0)  # b2 [N·m·s/rad]
LIMIT_SCALES = (1.0, 0.8, 0.6)  # real limits / nominal
NOMINAL_LIMITS = (250.0, 12.0)

#: The error-based scaler as in the paper's simulation 2.
PAPER_SCALER = {"policy": "semi_constant", "t_check": 0.05, "e1": 0.5, "e2": 10.0, "speedup": 1.05, "slowdown": 0.77, "initial_check": True}
METHOD_NAMES = ("none", "hollerbach", "toppra", "torque_limited", "semi_constant", "hyperbolic", "smooth", "nearest")
ROW_KEYS = ("method", "payload", "b2", "limit_scale", "travel_time", "max_error_2nd_half", "max_error", "rms_error", "saturation_time", "path_length", "finished")


def method_settings() -> dict[str, dict[str, Any]]:
    """The settings of each method. Offline methods and the torque-limited one are given the
    nominal model and the nominal limits only."""
    robot, path = PositioningTool(), paper_task().joint_path()
    optimal = baselines.toppra(robot, path, NOMINAL_LIMITS)
    return {
        "none": {"timing": "none"},
        "hollerbach": {"timing": "hollerbach"},  # computed in Rust on the nominal model and limits
        "toppra": {"timing": "offline", "offline_path": optimal.path},
        "torque_limited": {"timing": "torque_limited"},
        "semi_constant": {"timing": "error", **PAPER_SCALER},
        "hyperbolic": {"timing": "error", **PAPER_SCALER, "policy": "hyperbolic", "e_ok": 2.0, "min_factor": 0.77, "max_factor": 1.05},
        "smooth": {"timing": "error", **PAPER_SCALER, "rate_slew": 2.0},
        "nearest": {"timing": "nearest", **PAPER_SCALER},
    }


def grid() -> list[tuple[float, float, float]]:
    """Every (payload, b2, limit_scale) of the comparison."""
    return list(itertools.product(PAYLOADS, FRICTIONS, LIMIT_SCALES))


def run(out: str | Path = "out/compare", *, threads: int = 0, progress: bool = True, figures: bool = True, echo: bool = True) -> list[dict[str, Any]]:
    """Simulates every method at every grid point; writes compare.csv, compare.json, figures."""
    methods = method_settings()
    cases = [(name, point) for name in methods for point in grid()]
    settings = [{**methods[name], "payload": m, "friction": [0.0, b2], "limit_scale": k} for name, (m, b2, k) in cases]
    summaries = run_batch(settings, threads=threads, progress=progress, desc="compare")
    rows = [_row(name, point, s) for (name, point), s in zip(cases, summaries)]
    with write_atomically(Path(out)) as tmp:
        with open(tmp / "compare.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=ROW_KEYS)
            writer.writeheader()
            writer.writerows(rows)
        (tmp / "compare.json").write_text(json.dumps(rows, indent=1) + "\n")
        if figures:
            _figure(rows, tmp / "compare.png")
    if echo:
        print(format_table(rows))
        print(f"\nwrote {out}/ (compare.csv, compare.json, compare.png)")
    return rows


def _row(method: str, point: tuple[float, float, float], summary: dict[str, Any]) -> dict[str, Any]:
    payload, b2, limit_scale = point
    if "error" in summary:
        raise RuntimeError(f"{method} at payload={payload}, b2={b2}, limits={limit_scale}: {summary['error']}")
    return {"method": method, "payload": payload, "b2": b2, "limit_scale": limit_scale, **{k: summary[k] for k in ROW_KEYS[4:]}}


def _figure(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    baseline = {"payload": 0.0, "b2": 1.5, "limit_scale": 1.0}
    unknowns = [("payload", "payload m_p [kg]"), ("b2", "friction b2 [N·m·s/rad]"), ("limit_scale", "real limits / nominal")]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), sharey=True)
    colors = dict(zip(METHOD_NAMES, plt.cm.tab10(np.arange(len(METHOD_NAMES)))))
    for ax, (unknown, label) in zip(axes, unknowns):
        for method in METHOD_NAMES:
            picked = [r for r in rows if r["method"] == method and all(r[k] == v for k, v in baseline.items() if k != unknown)]
            picked.sort(key=lambda r: r[unknown])
            x = [r["max_error_2nd_half"] for r in picked]
            y = [r["travel_time"] for r in picked]
            ax.plot(x, y, "-o", color=colors[method], label=method, ms=4)
            ax.annotate(f"{picked[-1][unknown]:g}", (x[-1], y[-1]), fontsize=7, color=colors[method])
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("largest error, 2nd half of the motion [% of R]")
        ax.set_title(f"varying {label}\n(others: {', '.join(f'{k}={v:g}' for k, v in baseline.items() if k != unknown)})", fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("travel time [s]")
    axes[-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def format_table(rows: list[dict[str, Any]]) -> str:
    """Per method: mean and worst travel time and 2nd-half error over the grid, saturation."""
    lines = [f"{'method':15} {'travel mean':>11} {'travel max':>10} {'err2 mean':>10} {'err2 max':>9} {'sat mean [s]':>12} {'finished':>8}"]
    for method in METHOD_NAMES:
        picked = [r for r in rows if r["method"] == method]
        travel = np.array([r["travel_time"] for r in picked])
        err = np.array([r["max_error_2nd_half"] for r in picked])
        sat = np.array([r["saturation_time"] for r in picked])
        done = sum(r["finished"] for r in picked)
        lines.append(f"{method:15} {travel.mean():11.3f} {travel.max():10.3f} {err.mean():10.2f} {err.max():9.2f} {sat.mean():12.3f} {done:5d}/{len(picked)}")
    return "\n".join(lines)
