"""Issue 18, huge, tiny and non-finite scenario values name their key: every numeric key of the
shipped scenarios, set to 1e300, -1e300, 1e-300, 0, nan and inf, is accepted or refused with a
one-line ScenarioError naming that key, its numbers short (a value printed in full had 301
digits); the cases that named another key or the core's argument name their key now."""

import math
import re

import pytest

import trajscale as ts
from trajscale import scenario as scenarios

VALUES = [1e300, -1e300, 1e-300, 0.0, math.nan, math.inf]
#: Keys whose list lengths the shipped scenarios do not give (default absent), with their length.
ABSENT = {"plant.friction.viscous": "dof", "plant.friction.coulomb": "dof", "plant.armature": "dof", "controller.torque_limits": "dof", "sim.start": "dof", "plant.sensor.dropout": 2, "robot.tool_offset": 3}


def numeric_keys(settings, prefix=""):
    """Key paths of the numbers and number lists of resolved settings, with the list shape."""
    for key, value in settings.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from numeric_keys(value, path + ".")
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            yield path, None
        elif isinstance(value, list) and value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            yield path, len(value)
        elif isinstance(value, list) and value and all(isinstance(v, list) for v in value):
            yield path, (len(value), len(value[0]))


def cases():
    for name, run in [("paper_sim1", "scaled"), ("ur5_pick_place", "semi_constant")]:
        loaded = scenarios.builtin(name)
        dof = loaded.robot(run)[1]
        keys = dict(numeric_keys(scenarios.settings(loaded, run)))
        for key, size in ABSENT.items():
            keys.setdefault(key, dof if size == "dof" else size)
        for key, shape in sorted(keys.items()):
            if key == "path.waypoints.times" or (key == "robot.tool_offset" and name == "paper_sim1"):
                continue
            yield pytest.param(name, run, key, shape, id=f"{name}-{key}")


def value_of(shape, v):
    if shape is None:
        return v
    if isinstance(shape, int):
        return [v] * shape
    return [[v] * shape[1] for _ in range(shape[0])]


@pytest.mark.parametrize("name, run, key, shape", list(cases()))
def test_extreme_values_are_accepted_or_refused_naming_the_key_in_short(name, run, key, shape):
    loaded = scenarios.builtin(name)
    for v in VALUES:
        try:
            loaded.check(run, [{key: value_of(shape, v)}])
        except ts.ScenarioError as err:
            message = str(err)
            assert "\n" not in message and len(message) < 600, message
            assert not re.search(r"\d{25}", message), message  # a number printed in full
            # The key itself, or a key it is checked against (e2 > e1, dropout[1] > dropout[0]).
            names = {key, "scaler.policy.e2", "plant.sensor.dropout[1]"}
            assert any(err.field == k or err.field.startswith((f"{k}[", f"{k}.")) for k in names), (v, err.field, message)
        else:
            assert math.isfinite(v) or key in ("scaler.policy.e2", "scaler.nearest.ahead"), (key, v)  # infinity allowed only where it means "none"


@pytest.mark.parametrize(
    "key, value, message",
    [
        # before: "invalid `payload.mass`: [0] = 1e12 is beyond ±1e9" (the core's argument)
        ("plant.payload.mass", 1e12, "plant.payload.mass: must be within ±1e9, got 1e12"),
        ("plant.payload_change", {"t": 0.5, "mass": 1e12}, "plant.payload_change.mass: must be within ±1e9, got 1e12"),
        # before: accepted, a rotor of 1e12 kg·m²
        ("plant.armature", [1e12, 0.0], "plant.armature[0]: must be within ±1e9, got 1e12"),
        # before: 301 digits
        ("scaler.min_rate", 1e300, "scaler.min_rate: must be in (0, 1], got 1e300"),
        ("scaler.policy.e1", -1e300, "scaler.policy.e1: must be finite and >= 0, got -1e300"),
        ("plant.sensor.seed", 1e300, "plant.sensor.seed: must be a whole number >= 0 (at most 2^53), got 1e300"),
        ("sim.substeps", 1e-300, 'sim.substeps: must be "auto" or a whole number >= 1, got 1e-300'),
        ("plant.sensor.dropout", [1e-300, 1e-300], "plant.sensor.dropout[1]: must be after dropout[0] = 1e-300, got 1e-300"),
        # a value of the wrong type, as serde writes it
        ("plant.armature", 1e300, "plant.armature: invalid type: floating point `1e300`, expected a sequence"),
    ],
)
def test_the_fixed_messages(key, value, message):
    with pytest.raises(ts.ScenarioError) as info:
        scenarios.builtin("paper_sim1").check("scaled", [{key: value}])
    assert str(info.value).endswith(message), str(info.value)
