"""The grid of unknowns (what the controller does not know about the robot) that ``compare`` runs
every method over and ``tune --robust`` scores every trial over: the scenario's ``[unknowns]``
table, each list replaceable from the command line."""

from __future__ import annotations

import itertools
from typing import Any, Mapping, Sequence

#: The unknowns, in grid order, with their meaning and unit (override keys of a scenario run).
LABELS = {
    "payload": "payload [kg]",
    "friction": "viscous friction of every revolute joint [N·m·s/rad]",
    "limit_scale": "real torque limits / nominal",
}
NAMES = tuple(LABELS)


def of_scenario(scenario: Any, payloads: Sequence[float] | None = None, frictions: Sequence[float] | None = None, limit_scales: Sequence[float] | None = None) -> dict[str, list[float]]:
    """The grid's values: the scenario's ``[unknowns]``, each list replaced by the one given."""
    given = {"payload": payloads, "friction": frictions, "limit_scale": limit_scales}
    return {k: list(given[k] if given[k] is not None else scenario.unknowns.get(k, [])) for k in NAMES}


def grid(values: Mapping[str, Sequence[float]]) -> list[dict[str, float]]:
    """Every combination of the unknowns' values (``{name: values}``), as overrides; with no
    values, the one point of the scenario as it is (``[{}]``)."""
    keys = [k for k in NAMES if values.get(k)]
    return [dict(zip(keys, p)) for p in itertools.product(*(values[k] for k in keys))]
