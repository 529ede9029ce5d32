"""The equal-time baseline: the plan retimed uniformly (no feedback, constant rate ``T_plan / T``)
to the travel time ``T`` of an error-based run, simulated in Rust (``Scenario.evaluate`` with
``durations``). An error-based run is worth its time only where it beats this twin."""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from trajscale import backends
from trajscale import scenario as scenarios
from trajscale.backends import Backend

#: What a twin's name adds to its run's (``scaled`` → ``scaled/stretched``).
SUFFIX = "/stretched"
#: Uniform durations on a stretched curve (error against travel time).
CURVE_POINTS = 8


def name(run: str) -> str:
    """The name of ``run``'s stretched twin."""
    return f"{run}{SUFFIX}"


def error_based(scenario: scenarios.Scenario, run: str) -> bool:
    """Whether the error-based scaler times ``run`` (only those get a twin)."""
    return scenario.timing(run) in ("error", "nearest")


def with_status(result: Mapping[str, Any]) -> dict[str, Any]:
    """A result of ``Scenario.evaluate`` with its ``status``: ``ok`` or ``failed`` (it has an
    ``error``)."""
    return {"status": "failed" if "error" in result else "ok", **result}


def twins(
    scenario: scenarios.Scenario,
    run: str,
    rows: Sequence[Mapping[str, Any]],
    results: Sequence[Mapping[str, Any]],
    *,
    backend: Backend = Backend(),
) -> list[dict[str, Any]]:
    """The stretched twin of each result of ``run`` (simulated with the overrides ``rows``, one
    per result): the plan with the same overrides, retimed to the result's travel time. A result
    that failed or did not finish has no travel time to stretch to: its twin is ``skipped``."""
    out: list[dict[str, Any]] = []
    todo = []
    for i, r in enumerate(results):
        if "error" in r or r.get("status", "ok") != "ok":
            out.append({"status": "skipped", "error": "its run failed"})
        elif not r.get("finished") or r.get("travel_time") is None:
            out.append({"status": "skipped", "error": "its run did not finish"})
        else:
            out.append({})
            todo.append(i)
    if todo:
        durations = [results[i]["travel_time"] for i in todo]
        parts = backends.evaluate_chunks(scenario, run, [dict(rows[i]) for i in todo], backend=backend, count=len(todo), durations=durations)
        for i, r in zip(todo, (r for part in parts for r in part)):
            out[i] = with_status(r)
    return out


def ratio(error: float | None, twin_error: float | None) -> float | None:
    """The run's error over its twin's (below 1: the run beats the plan stretched to its time)."""
    if error is None or twin_error is None or twin_error <= 0 or not math.isfinite(twin_error):
        return None
    return error / twin_error


def curve(
    scenario: scenarios.Scenario,
    run: str,
    low: float,
    high: float,
    points: Sequence[Mapping[str, Any]] = ({},),
    *,
    metric: str,
    count: int = CURVE_POINTS,
    backend: Backend = Backend(),
) -> list[dict[str, Any]]:
    """The stretched curve: the plan of ``run`` retimed uniformly to ``count`` durations from
    ``low`` to ``high`` [s], each simulated at every one of ``points`` (overrides of unknowns);
    per duration the worst ``travel_time`` and ``metric`` over the points (None if one failed)."""
    durations = [float(d) for d in np.linspace(low, high, count)] if high > low else [float(low)]
    rows = [dict(p) for _ in durations for p in points]
    times = [d for d in durations for _ in points]
    results = [r for part in backends.evaluate_chunks(scenario, run, rows, backend=backend, count=len(rows), durations=times) for r in part]
    out = []
    for k, duration in enumerate(durations):
        mine = results[k * len(points) : (k + 1) * len(points)]
        failed = any("error" in r or r.get(metric) is None for r in mine)
        out.append({"duration": duration, "travel_time": max(r.get("travel_time") or duration for r in mine), metric: None if failed else max(r[metric] for r in mine)})
    return out
