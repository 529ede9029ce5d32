"""Scenario files from Python: the shipped ones load with their runs, every bad value is refused
with one line naming the file and the key, and Python holds no copy of the schema."""

import json

import pytest

import trajscale as ts
from trajscale import scenario
from trajscale.scenario import ScenarioError

GOOD = """
name = "demo"
[robot]
name = "positioning_tool"
[path.paper_circle]
[scaler]
t_check = 0.1
[[runs]]
name = "a"
timing = "error"
"""


def test_shipped_scenarios_have_the_papers_runs():
    assert {"paper_sim1", "paper_sim2", "paper_compare"} <= set(scenario.builtin_names())
    sim1, sim2 = scenario.builtin("paper_sim1"), scenario.builtin("paper_sim2")
    assert sim1.runs == ["none", "scaled", "scaled_initial_check", "speed_aware"]
    assert sim2.runs == ["none", "scaled", "nearest", "speed_aware"]
    assert scenario.settings(sim1, "scaled")["scaler"]["t_check"] == 0.5
    assert scenario.settings(sim2, "nearest")["scaler"]["t_check"] == 0.05
    assert scenario.settings(sim1, "scaled_initial_check")["scaler"]["initial_check"] is True
    assert scenario.settings(sim1, "scaled")["scaler"]["initial_check"] is False
    assert sim2.timing("nearest") == "nearest"


@pytest.mark.parametrize(
    "text, key, words",
    [
        (GOOD + "colour = 3\n", "runs[0].colour", "not a known key"),
        (GOOD.replace("t_check = 0.1", 't_check = "fast"'), "scaler.t_check", "invalid type"),
        (GOOD.replace("t_check = 0.1", "t_check = -1.0"), "scaler.t_check", "> 0"),
        (GOOD + "plant.sensor.noise_std = inf\n", "runs[0].plant.sensor.noise_std", "finite"),
        (GOOD + "plant.sensor.noise_std = -1\n", "runs[0].plant.sensor.noise_std", ">= 0"),
        (GOOD + "plant.sensor.dropout = [nan, 1]\n", "runs[0].plant.sensor.dropout[0]", "finite"),
        (GOOD + "plant.payload.mass = -1\n", "runs[0].plant.payload.mass", "must be >= 0"),
        (GOOD.replace('timing = "error"', 'timing = "magic"'), "runs[0].timing", "must be one of"),
        (GOOD + "[extra]\n", "extra", "not a known key"),
        (GOOD + '[[runs]]\nname = "a"\ntiming = "none"\n', "runs[1].name", "repeats"),
        (GOOD.replace("t_check = 0.1", "policy = { e1 = 5.0, e2 = 2.0 }"), "scaler.policy.e2", "must be > e1"),
        ("name = 'x'\nruns = [", "", "not valid TOML: line 2"),
    ],
)
def test_bad_scenarios_name_the_key_and_the_file(tmp_path, text, key, words):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        scenario.load(path)
    message = str(info.value)
    assert info.value.field == key and info.value.file == str(path)
    assert message.startswith(f"{path}: {key + ': ' if key else ''}") and words in message and "\n" not in message
    assert isinstance(info.value, ts.ConfigError) and isinstance(info.value, ValueError)


def test_a_scenario_that_is_not_utf8_is_one_message(tmp_path):
    path = tmp_path / "latin.toml"
    path.write_bytes(GOOD.encode() + b"# caf\xe9\n")
    with pytest.raises(ScenarioError, match=r"latin.toml: is not UTF-8 text \(byte \d+\)"):
        scenario.load(path)


def test_runs_merge_their_tables_over_the_scenarios(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(GOOD + "scaler.policy.speedup = 1.2\nplant.payload.mass = 0.5\n")
    settings = scenario.settings(scenario.load(path), "a")
    assert settings["scaler"]["t_check"] == 0.1 and settings["scaler"]["policy"]["speedup"] == 1.2
    assert settings["plant"]["payload"]["mass"] == 0.5
    assert settings["scaler"]["policy"]["e2"] == 10.0  # a default, filled in by Rust


def test_overrides_are_checked_by_the_schema(tmp_path):
    loaded = scenario.Scenario.parse(GOOD, "demo.toml")
    with pytest.raises(ScenarioError) as info:
        loaded.check("a", [{"t_check": -1.0}])
    assert info.value.field == "scaler.t_check"
    with pytest.raises(ScenarioError) as info:
        loaded.check("a", [{"plant.payload.colour": 1.0}])
    assert info.value.field == "plant.payload.colour"
    (resolved,) = loaded.check("a", [{"payload": 2.0, "friction": 3.0, "limit_scale": 0.5}])
    plant = json.loads(resolved)["plant"]
    assert plant["payload"]["mass"] == 2.0 and plant["friction"]["viscous"] == [0.0, 3.0] and plant["limit_scale"] == 0.5
    bad = ts.evaluate(loaded, "a", [{"e1": 20.0}])  # a rule between keys, broken by one row: that row's error
    assert "scaler.policy.e2" in bad[0]["error"]

