"""Scenario files (TOML). The schema, its defaults and its checks live in Rust
(``crates/trajscale-scenario``); this module finds the shipped scenarios and runs many
variants of a run (:func:`evaluate`), the entry point of ``compare``, ``sweep`` and ``tune``.

A scenario has ``name``, ``description``, the tables ``[robot]``, ``[path]``, ``[controller]``,
``[plant]``, ``[error]``, ``[scaler]``, ``[torque_limited]``, ``[sim]`` and ``[[runs]]``; each run
has a ``name``, a ``timing`` and any of those tables' keys over the scenario's. Every error is a
:class:`ScenarioError` whose one-line message names the file and the key path (``field``).
"""

from __future__ import annotations

import json
import warnings
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Mapping

from trajscale._core import Scenario, ScenarioError

__all__ = ["Scenario", "ScenarioError", "load", "builtin", "builtin_names", "settings", "evaluate", "offline_path"]


def load(path: str | Path) -> Scenario:
    """Reads and checks a scenario file; a bare name (no folder, no suffix) that is not a file is
    a shipped scenario (:func:`builtin_names`). What its URDF robots accepted as given or chose
    by default (the tool frame among equals) is shown once, as a ``URDFWarning``."""
    path = Path(path)
    if not path.exists() and path.suffix == "" and path.parent == Path("."):
        return builtin(path.name)
    scenario = Scenario.load(str(path))
    _warn_robots(scenario)
    return scenario


def _warn_robots(scenario: Scenario) -> None:
    from trajscale.robots import URDFWarning

    shown = set()
    for run in scenario.runs:
        try:
            lines = scenario.robot_warnings(run)
        except ScenarioError:  # raised with the run's other errors when it is prepared
            continue
        for line in lines:
            if line not in shown:
                shown.add(line)
                warnings.warn(f"{scenario.source}: robot: {line}", URDFWarning, stacklevel=3)


def _shipped(name: str) -> Path:
    return Path(str(resources.files("trajscale.scenarios").joinpath(f"{name}.toml")))


def builtin(name: str) -> Scenario:
    """A scenario shipped with the package (``paper_sim1``, ``paper_sim2``, ...)."""
    path = _shipped(name)
    if not path.is_file():
        error = ScenarioError(f"{name}: is neither a file nor a shipped scenario (have: {', '.join(builtin_names())})")
        error.field, error.file = "", name
        raise error
    return Scenario.load(str(path))


def builtin_names() -> list[str]:
    """Names of the shipped scenarios."""
    files = resources.files("trajscale.scenarios").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


def settings(scenario: Scenario, run: str) -> dict[str, Any]:
    """The resolved settings of ``run`` (every table, defaults filled in)."""
    return json.loads(scenario.settings_json(run))


def offline_path(scenario: Scenario, run: str):
    """The path a ``toppra`` run follows: TOPP-RA's time-optimal timing of the run's joint path
    under the nominal model and torque limits (``None`` for other timings)."""
    if scenario.timing(run) != "toppra":
        return None
    return _toppra(scenario, run, scenario.source)


@lru_cache(maxsize=16)
def _toppra(scenario: Scenario, run: str, source: str):
    from trajscale.toppra_adapter import time_optimal

    class Model:
        def inverse_dynamics(self, q, dq, ddq):
            return scenario.inverse_dynamics(run, q, dq, ddq)

    _, _, limits, _ = scenario.robot(run)
    return time_optimal(Model(), scenario.joint_path(run), limits).path


def evaluate(
    scenario: Scenario,
    run: str,
    settings_rows: Iterable[Mapping[str, Any]] = ({},),
    unknowns: Iterable[Mapping[str, Any]] = ({},),
    *,
    threads: int = 0,
) -> list[dict[str, Any]]:
    """Figures of merit of ``run`` for every pair of a settings row and an unknowns row, settings
    major (``[(s0, u0), (s0, u1), ..., (s1, u0), ...]``); both are dicts of overrides, merged (the
    unknowns last), all simulated in one call of Rust on ``threads`` threads (0: every core; more
    are capped). Many runs in chunks, or on Ray: :func:`trajscale.backends.evaluate_chunks`.

    An override's key is a key path of the scenario (``scaler.t_check``, ``plant.payload.mass``),
    a key of ``[scaler]`` (``t_check``), or one of ``payload`` [kg], ``friction`` (viscous, on every
    revolute joint) and ``limit_scale``; ``None`` removes the key. Each result is a dict with
    ``travel_time`` [s], ``finished``, ``max_error``, ``max_error_2nd_half``, ``rms_error`` (in the
    run's error unit, ``Scenario.unit``), ``path_length`` [m], ``max_torque`` (per joint),
    ``saturation_time`` [s] (non-finite values are ``None``), or ``{"error": message}`` for a run
    that failed. A bad override raises :class:`ScenarioError` naming its key. Ctrl-C stops within
    a second (``KeyboardInterrupt``).
    """
    from trajscale.batch import threads_for

    unknowns = [dict(u) for u in unknowns]
    pairs = [{**dict(s), **u} for s in settings_rows for u in unknowns]
    return scenario.evaluate(run, pairs, offline_path(scenario, run), threads_for(threads))
