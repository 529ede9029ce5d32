"""Figures in the manner of the paper's: tool paths with the reference circle (Figs. 5, 7),
travel time against clock time (Figs. 6, 8), and error and rate against time. Legends and units
come from the traces (each run's ``label`` and error ``unit``)."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from trajscale.simulation import Trace  # noqa: E402

#: Colours and line styles by timing, taken in the order of the runs of that timing.
STYLES = {
    "none": [("tab:red", "--")],
    "error": [("tab:blue", "-"), ("tab:green", "-."), ("tab:orange", ":"), ("tab:brown", "-")],
    "nearest": [("tab:purple", "-"), ("tab:pink", "-.")],
}
OTHER = [("tab:olive", "-"), ("tab:cyan", "--"), ("tab:gray", ":")]


def _styles(traces: Mapping[str, Trace]) -> dict[str, dict]:
    """Each run's colour, line style and legend (its label)."""
    used: dict[str, int] = {}
    out = {}
    for name, trace in traces.items():
        palette = STYLES.get(trace.timing, OTHER)
        k = used.get(trace.timing, 0)
        used[trace.timing] = k + 1
        color, line = palette[k % len(palette)]
        out[name] = {"color": color, "linestyle": line, "label": trace.label or name}
    return out


def _units(traces: Mapping[str, Trace]) -> str:
    return ", ".join(dict.fromkeys(t.unit for t in traces.values()))


def com_paths(traces: Mapping[str, Trace], centre: tuple[float, float], radius: float, title: str, path: Path) -> Path:
    """Paths of the tool point [m] with the reference circle (``centre``, ``radius`` [m])."""
    styles = _styles(traces)
    fig, ax = plt.subplots(figsize=(6, 6))
    angle = np.linspace(0, 2 * np.pi, 400)
    ax.plot(centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle), color="black", lw=1, label="reference path")
    for name, trace in traces.items():
        ax.plot(trace.p[:, 0], trace.p[:, 1], lw=1.4, **styles[name])
        ax.plot(*trace.p[0], "o", color=styles[name]["color"], ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return _save(fig, path)


def travel_times(traces: Mapping[str, Trace], title: str, path: Path) -> Path:
    """Travel time of the motion against clock time (steps at the checks)."""
    styles = _styles(traces)
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, trace in traces.items():
        moving = trace.rate > 0
        ax.step(trace.t[moving], trace.travel_time[moving], where="post", lw=1.6, **styles[name])
    ax.set_xlabel("clock time t [s]")
    ax.set_ylabel("time of the motion [s]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def errors_and_rates(traces: Mapping[str, Trace], title: str, path: Path) -> Path:
    """Tracking error (log scale, in the traces' unit) and rate ds/dt against clock time."""
    styles = _styles(traces)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for name, trace in traces.items():
        top.semilogy(trace.t, np.maximum(trace.error, 1e-4), lw=1.2, **styles[name])
        bottom.plot(trace.t, trace.rate, lw=1.2, **styles[name])
    top.set_ylabel(f"tracking error [{_units(traces)}]")
    top.set_title(title)
    bottom.set_ylabel("rate ds/dt")
    bottom.set_xlabel("clock time t [s]")
    for ax in (top, bottom):
        ax.grid(alpha=0.3, which="both")
    top.legend(fontsize=8)
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
