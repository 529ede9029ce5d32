"""Closed-loop simulation of a scenario's runs: a :class:`Trace` of whole numpy columns per run
(the loop runs in Rust) and its CSV."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from trajscale import scenario as scenarios
from trajscale.scenario import Scenario


@dataclass
class Trace:
    """One row per control tick. Units: s, rad or m, N·m or N; ``error`` in the run's unit
    (``unit``: % of its scale, mm or deg); ``p`` is the tool point [m]."""

    t: np.ndarray
    s: np.ndarray
    rate: np.ndarray
    travel_time: np.ndarray
    error: np.ndarray
    q: np.ndarray  # (ticks, dof) joint positions
    q_ref: np.ndarray  # (ticks, dof) joint references
    tau: np.ndarray  # (ticks, dof) applied torques
    p: np.ndarray  # (ticks, dim) tool point [m]
    p_ref: np.ndarray  # (ticks, dim) reference tool point [m]
    saturated: np.ndarray  # (ticks,) a torque at its limit
    summary: dict[str, Any] = field(default_factory=dict)
    name: str = ""
    unit: str = "%"
    label: str = ""  # the run's legend in figures (its scenario ``label``; default its name)
    timing: str = ""  # how the run is timed (``none``, ``error``, ``nearest``, ...)
    #: The speed-aware policy's estimate at the last check (docs/speed-aware.md), in the run's
    #: unit: the part of the error no rate removes, and the part it puts on speed (NaN for other
    #: timings; not in the CSV).
    static_error: np.ndarray | None = None
    speed_error: np.ndarray | None = None

    def columns(self) -> list[str]:
        """The CSV's column names: ``t, s, rate, travel_time, error, q1.., q1_ref.., tau1..``,
        the tool point (``x, y[, z]``), its reference (``x_ref, ...``) and ``saturated``."""
        dof, dim = self.q.shape[1], self.p.shape[1]
        axes = ["x", "y", "z"][:dim] if dim <= 3 else [f"p{i + 1}" for i in range(dim)]
        joints = range(1, dof + 1)
        return [
            "t", "s", "rate", "travel_time", "error",
            *(f"q{i}" for i in joints), *(f"q{i}_ref" for i in joints), *(f"tau{i}" for i in joints),
            *axes, *(f"{a}_ref" for a in axes), "saturated",
        ]  # fmt: skip

    def table(self) -> np.ndarray:
        """The CSV's columns as one ``(ticks, columns)`` array (``saturated`` as 0 or 1)."""
        return np.column_stack([self.t, self.s, self.rate, self.travel_time, self.error, self.q, self.q_ref, self.tau, self.p, self.p_ref, self.saturated.astype(float)])

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Writes the trace as CSV (:meth:`columns`); every number reads back exactly (17
        significant digits)."""
        path = Path(path)
        np.savetxt(path, self.table(), fmt="%.17g", delimiter=",", header=",".join(self.columns()), comments="")
        return path

    @classmethod
    def read_csv(cls, path: str | os.PathLike[str]) -> "Trace":
        """Reads a trace written by :meth:`to_csv` (every column; ``summary`` is not stored)."""
        path = Path(path)
        with open(path) as f:
            header = f.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        dof = sum(1 for h in header if h.startswith("tau"))
        dim = (len(header) - 6 - 3 * dof) // 2
        at = 5
        blocks = []
        for width in (dof, dof, dof, dim, dim):
            blocks.append(data[:, at : at + width])
            at += width
        return cls(*(data[:, i] for i in range(5)), *blocks, saturated=data[:, at] != 0, name=path.stem, label=path.stem)


def simulate(scenario: Scenario, run: str | None = None, overrides: dict[str, Any] | None = None) -> Trace:
    """Simulates one run of ``scenario`` (``run`` may be omitted when it has only one), with
    ``overrides`` of its settings as in :func:`trajscale.scenario.evaluate`."""
    names = scenario.runs
    if run is None:
        if len(names) != 1:
            raise scenarios.ScenarioError(f"{scenario.source}: runs: name one of {', '.join(names)}")
        run = names[0]
    columns, summary = scenario.simulate(run, scenarios.offline_path(scenario, run) if run in names else None, overrides)
    return Trace(**columns, summary=summary, name=run, unit=scenario.unit(run), label=scenario.label(run), timing=scenario.timing(run))


def simulate_scenario(scenario: Scenario) -> dict[str, Trace]:
    """Every run of a scenario, by name (the first that fails raises; ``trajscale run`` records
    failures instead, :func:`trajscale.run.run_scenario`)."""
    return {name: simulate(scenario, name) for name in scenario.runs}


def summary(scenario: Scenario, name: str, trace: Trace) -> dict[str, Any]:
    """Run ``name``'s figures of merit with its status, timing, error unit and resolved settings
    (an entry of ``summary.json``)."""
    return {"status": "ok", **trace.summary, "timing": scenario.timing(name), "unit": trace.unit, "settings": scenarios.settings(scenario, name)}


def summaries(scenario: Scenario, traces: dict[str, Trace]) -> dict[str, dict[str, Any]]:
    """:func:`summary` of each run."""
    return {name: summary(scenario, name, trace) for name, trace in traces.items()}
