"""The speed-aware policy (docs/speed-aware.md): the Python class, its estimate, exact pickling,
and the checks of issue 16 on the shipped scenarios. Every stretched twin is computed here, by
running the scenario's fixed-timing run with the path's duration overridden (no feedback)."""

import pickle
import statistics

import numpy as np
import pytest

import trajscale
from trajscale import compare, scenario, tune

#: Travel times closer than this [s] are the same time (a finish rounds up to the next 1 ms tick).
TICK = 1.5e-3


def plan_duration(loaded, run="none"):
    path = scenario.settings(loaded, run)["path"]
    if path.get("paper_circle"):
        return path["paper_circle"]["duration"]
    if path.get("waypoints"):
        return path["waypoints"]["times"][-1]
    return path["cartesian"]["duration"]


def stretched_override(loaded, duration):
    """Overrides that make the plan last ``duration`` [s], uniformly."""
    path = scenario.settings(loaded, "none")["path"]
    if path.get("paper_circle"):
        return {"path.paper_circle.duration": duration}
    if path.get("waypoints"):
        times = path["waypoints"]["times"]
        return {"path.waypoints.times": [t * duration / times[-1] for t in times]}
    return {"path.cartesian.duration": duration}


def dominates(a, b):
    """``a`` has no more time and no more error than ``b``, and is better in one (ties within a tick)."""
    ta, tb, ea, eb = a["travel_time"], b["travel_time"], a["max_error_2nd_half"], b["max_error_2nd_half"]
    no_worse = ta <= tb + TICK and ea <= eb
    return no_worse and (ta < tb - TICK or ea < eb)


def stretched(loaded, result, unknowns=None):
    (twin,) = loaded.evaluate("none", [{**stretched_override(loaded, result["travel_time"]), **(unknowns or {})}])
    return twin


def medians(rows):
    return {k: statistics.median(r[k] for r in rows) for k in ("travel_time", "max_error_2nd_half")}


# ---- the class ---------------------------------------------------------------------------------


def test_the_policy_checks_its_parameters_and_pickles():
    p = trajscale.SpeedAware(2.0, 0.5, memory=0.8)
    assert (p.target, p.speed_error, p.memory) == (2.0, 0.5, 0.8)
    assert repr(pickle.loads(pickle.dumps(p))) == repr(p) == "SpeedAware(target=2, speed_error=0.5, memory=0.8)"
    for bad, field in [((0.0, 0.5), "target"), ((1.0, -1.0), "speed_error"), ((1.0, 0.5, float("nan")), "memory")]:
        with pytest.raises(trajscale.ConfigError) as err:
            trajscale.SpeedAware(*bad)
        assert err.value.field == field


def test_a_pickled_scaler_resumes_bit_for_bit_with_its_fit():
    t = np.arange(0, 6, 1e-3)
    rate_error = 1.0 + 3.0 * np.abs(np.sin(2 * t))  # an error that a scalar scaler fits against its rate
    a = trajscale.TimeScaler(10.0, 0.05, trajscale.SpeedAware(2.0, 0.5), max_rate=2.0)
    a.run(t[:3000], rate_error[:3000])
    assert a.estimate() is not None
    b = pickle.loads(pickle.dumps(a))
    assert b.estimate() is None or b.estimate() == a.estimate()
    ra, rb = a.run(t[3000:], rate_error[3000:]), b.run(t[3000:], rate_error[3000:])
    for key in ("s", "rate", "travel_time"):
        np.testing.assert_array_equal(ra[key], rb[key])
    assert a.estimate() == b.estimate()


def test_the_estimate_says_why_and_only_for_this_policy():
    semi = trajscale.TimeScaler(2.0, 0.05, trajscale.SemiConstant(0.5, 10.0, 1.05, 0.77))
    semi.update(0.1, 3.0)
    assert semi.estimate() is None
    sa = trajscale.TimeScaler(2.0, 0.05, trajscale.SpeedAware(2.0, 0.5))
    assert sa.estimate() is None
    sa.update(0.0, 1.0)
    sa.update(0.06, 1.0)
    e = sa.estimate()
    assert set(e) == {"static_error", "speed_gain", "accel_gain", "speed_error", "budget"}
    assert e["budget"] == pytest.approx(max(2.0 - e["static_error"], 0.5))


def test_a_trace_carries_the_estimate_for_the_figure():
    loaded = scenario.builtin("panda_circle")
    trace = trajscale.simulate(loaded, "speed_aware")
    checked = np.isfinite(trace.static_error)
    assert checked.mean() > 0.9 and np.all(trace.static_error[checked] >= 0) and np.all(trace.speed_error[checked] >= 0)
    assert np.all(np.isnan(trajscale.simulate(loaded, "semi_constant").static_error))


# ---- issue 16's checks on the shipped scenarios --------------------------------------------------

#: Scenario → the paper policy's run.
PAPER_RUN = {"paper_sim2": "scaled", "panda_circle": "semi_constant", "ur5_pick_place": "semi_constant"}


@pytest.mark.parametrize("name", sorted(PAPER_RUN))
def test_nominally_speed_aware_is_dominated_neither_by_its_stretched_twin_nor_by_the_paper(name):
    loaded = scenario.builtin(name)
    (sa,) = loaded.evaluate("speed_aware", [{}])
    (paper,) = loaded.evaluate(PAPER_RUN[name], [{}])
    twin = stretched(loaded, sa)
    assert sa["finished"] and abs(twin["travel_time"] - sa["travel_time"]) <= TICK
    assert not dominates(twin, sa), (sa, twin)
    assert not dominates(paper, sa), (sa, paper)


@pytest.mark.parametrize("name", sorted(PAPER_RUN))
def test_at_the_median_over_the_compare_grid_speed_aware_is_not_dominated(name):
    loaded = scenario.builtin(name)
    points = tune.unknowns_grid(loaded)  # compare's default grid: the scenario's [unknowns]
    sa = loaded.evaluate("speed_aware", points)
    paper = loaded.evaluate(PAPER_RUN[name], points)
    twins = loaded.evaluate("none", [{**stretched_override(loaded, r["travel_time"]), **p} for r, p in zip(sa, points)])
    assert all(r["finished"] for r in sa)
    m_sa, m_paper, m_twin = medians(sa), medians(paper), medians(twins)
    assert not dominates(m_twin, m_sa), (m_sa, m_twin)
    assert not dominates(m_paper, m_sa), (m_sa, m_paper)


def test_a_static_error_does_not_slow_speed_aware_down():
    loaded = scenario.builtin("ur5_heavy_payload")
    plan = plan_duration(loaded)
    (none,) = loaded.evaluate("none", [{}])
    (sa,) = loaded.evaluate("speed_aware", [{}])
    (paper,) = loaded.evaluate("semi_constant", [{}])
    assert none["max_error_2nd_half"] > 5.0  # the error at the plan's speed is above e2 = 5 mm
    assert paper["travel_time"] > 5 * plan
    assert sa["finished"] and sa["travel_time"] <= 1.5 * plan
    assert sa["max_error_2nd_half"] <= 1.05 * paper["max_error_2nd_half"]


@pytest.mark.parametrize("name", ["paper_sim2", "panda_circle"])
def test_where_error_depends_on_speed_each_second_buys_as_much_as_the_papers(name):
    loaded = scenario.builtin(name)
    (none,) = loaded.evaluate("none", [{}])
    (sa,) = loaded.evaluate("speed_aware", [{}])
    (paper,) = loaded.evaluate(PAPER_RUN[name], [{}])
    gain = lambda r: (none["max_error_2nd_half"] - r["max_error_2nd_half"]) / (r["travel_time"] - none["travel_time"])
    assert sa["travel_time"] > none["travel_time"] + TICK and paper["travel_time"] > none["travel_time"] + TICK
    assert gain(sa) >= gain(paper) > 0


def test_tune_tunes_the_policy_s_parameters(tmp_path):
    space = tune.parse_space(["target=0.5:5", "speed_error=0.1:2", "memory=0.2:3:log"])
    report = tune.run("panda_circle", space, tmp_path, run_name="speed_aware", trials=6, progress=False, echo=False)
    assert report["trials"] == 6
    written = (tmp_path / "scaler.toml").read_text()
    assert "speed_aware" in written and "target" in written
    chosen = report["chosen"]
    (again,) = scenario.builtin("panda_circle").evaluate("speed_aware", [{k: chosen[k] for k in ("target", "speed_error", "memory")}])
    assert again["travel_time"] == pytest.approx(chosen["travel_time"], abs=1e-12)


def test_every_shipped_scenario_has_a_speed_aware_run():
    for name in scenario.builtin_names():
        loaded = scenario.builtin(name)
        assert "speed_aware" in loaded.runs, name
        assert scenario.settings(loaded, "speed_aware")["scaler"]["policy"]["kind"] == "speed_aware", name
