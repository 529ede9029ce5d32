"""Closed-loop simulation of the paper's task from Python: settings in, a :class:`Trace` out.

The whole run executes in Rust (``trajscale._core.simulate_paper``); this module only wraps
the arrays it returns.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from trajscale import _core
from trajscale.scenario import Scenario

#: Columns of a trace's CSV, in order.
CSV_COLUMNS = ("t", "s", "rate", "travel_time", "error", "q1", "q2", "q1_ref", "q2_ref", "tau1", "tau2", "x", "y", "x_ref", "y_ref")


@dataclass
class Trace:
    """One row per control tick. Units: s, m, rad, N, N·m; ``error`` in % of the circle radius."""

    t: np.ndarray
    s: np.ndarray
    rate: np.ndarray
    travel_time: np.ndarray
    error: np.ndarray
    q: np.ndarray  # (ticks, 2) joint positions [m, rad]
    q_ref: np.ndarray  # (ticks, 2) joint references
    tau: np.ndarray  # (ticks, 2) applied torques [N, N·m]
    p: np.ndarray  # (ticks, 2) arm CoM [m]
    p_ref: np.ndarray  # (ticks, 2) reference CoM [m]
    saturated: np.ndarray  # (ticks,) a torque at its limit
    summary: dict[str, Any] = field(default_factory=dict)
    name: str = ""

    def table(self) -> np.ndarray:
        """The CSV's columns as one ``(ticks, 15)`` array."""
        return np.column_stack([self.t, self.s, self.rate, self.travel_time, self.error, self.q, self.q_ref, self.tau, self.p, self.p_ref])

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Writes the trace as CSV with :data:`CSV_COLUMNS`; every number reads back exactly
        (17 significant digits)."""
        path = Path(path)
        np.savetxt(path, self.table(), fmt="%.17g", delimiter=",", header=",".join(CSV_COLUMNS), comments="")
        return path

    @classmethod
    def read_csv(cls, path: str | os.PathLike[str]) -> "Trace":
        """Reads a trace written by :meth:`to_csv` (``saturated`` and ``summary`` are not stored)."""
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        cols = [data[:, i] for i in range(5)]
        pairs = [data[:, i : i + 2] for i in range(5, 15, 2)]
        return cls(*cols, *pairs, saturated=np.zeros(len(data), dtype=bool), name=Path(path).stem)


def _run_settings(scenario: Scenario | Mapping[str, Any], run: str | None) -> tuple[str, dict[str, Any]]:
    if isinstance(scenario, Scenario):
        if run is None:
            if len(scenario.runs) != 1:
                raise _core.ConfigError(f"`run` must name one of {', '.join(scenario.runs)}")
            run = next(iter(scenario.runs))
        if run not in scenario.runs:
            raise _core.ConfigError(f"`run` {run!r} is not in scenario {scenario.name!r}")
        return run, dict(scenario.runs[run])
    settings = dict(scenario)
    return str(settings.pop("name", run or "")), settings


def simulate(scenario: Scenario | Mapping[str, Any], run: str | None = None) -> Trace:
    """Simulates one run: a settings dict (keys of ``trajscale.scenario.RUN_SCHEMA``), or a
    run of a :class:`Scenario` (``run`` may be omitted when it has only one)."""
    name, settings = _run_settings(scenario, run)
    columns, summary = _core.simulate_paper(settings)
    return Trace(**columns, summary=summary, name=name)


def simulate_scenario(scenario: Scenario) -> dict[str, Trace]:
    """Every run of a scenario, by name."""
    return {name: simulate(scenario, name) for name in scenario.runs}


def simulate_many(settings: list[Mapping[str, Any]], threads: int = 0) -> list[dict[str, Any]]:
    """Summaries of many runs, simulated in parallel in Rust (``threads = 0``: all cores)."""
    return _core.simulate_paper_many([dict(s) for s in settings], threads)
