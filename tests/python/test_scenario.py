"""Scenario files: shipped ones load, and every kind of bad input names the key and the file."""

import pytest

from trajscale import scenario
from trajscale.scenario import ScenarioError

GOOD = """
name = "demo"
[defaults]
t_check = 0.1
[[runs]]
name = "a"
timing = "error"
"""


def test_shipped_scenarios_have_the_papers_runs():
    assert scenario.builtin_names() == ["paper_sim1", "paper_sim2"]
    sim1, sim2 = scenario.builtin("paper_sim1"), scenario.builtin("paper_sim2")
    assert list(sim1.runs) == ["none", "scaled", "scaled_initial_check"]
    assert list(sim2.runs) == ["none", "scaled", "nearest"]
    assert sim1.runs["scaled"]["t_check"] == 0.5 and sim2.runs["nearest"]["t_check"] == 0.05
    assert sim2.runs["nearest"]["initial_check"] is True


@pytest.mark.parametrize(
    "text, key",
    [
        (GOOD + "colour = 3\n", "runs[0].colour"),
        (GOOD.replace('name = "demo"', ""), "name"),
        (GOOD.replace("t_check = 0.1", 't_check = "fast"'), "defaults.t_check"),
        (GOOD.replace("t_check = 0.1", "t_check = -1.0"), "defaults.t_check"),
        (GOOD.replace('timing = "error"', 'timing = "magic"'), "runs[0].timing"),
        (GOOD.replace("t_check = 0.1", "friction = [1.0]"), "defaults.friction"),
        (GOOD + "[extra]\n", "extra"),
        (GOOD + '[[runs]]\nname = "a"\n', "runs[1].name"),
        ("name = 'x'\n[[runs]]\ntiming = 'none'\n", "runs[0].name"),
        ("name = 'x'\nruns = [", "file"),
        (GOOD.replace("t_check = 0.1", "e1 = 5.0\ne2 = 2.0"), "runs[0].e2"),
    ],
)
def test_bad_scenarios_name_the_key_and_the_file(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        scenario.load(path)
    assert info.value.field == key
    assert str(path) in str(info.value) and f"`{key}`" in str(info.value)
    assert isinstance(info.value, ValueError)


def test_a_good_file_merges_defaults_into_runs(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    loaded = scenario.load(path)
    assert loaded.runs == {"a": {"t_check": 0.1, "timing": "error"}}


def test_schema_and_core_know_the_same_keys():
    from trajscale import _core

    # offline_path holds arrays and is given from Python, not from a file
    assert set(scenario.RUN_SCHEMA) == set(_core.RUN_KEYS) - {"offline_path"}
