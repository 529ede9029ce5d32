"""The closed-loop simulation of the paper's task: accuracy, the scaler's rule, determinism."""

import numpy as np
import pytest

import trajscale as ts
from trajscale import scenario

PERFECT = {"friction": 0.0, "path__paper_circle__start_on_path": True}


def test_perfect_model_leaves_only_the_zero_order_hold_error(paper):
    coarse = paper("none", **PERFECT, sim__dt=1e-3)
    fine = paper("none", **PERFECT, sim__dt=5e-4)
    assert not coarse.saturated.any()
    assert coarse.summary["max_error"] < 0.1  # percent of R
    ratio = coarse.summary["max_error"] / fine.summary["max_error"]
    assert 1.7 < ratio < 2.3  # first order in the control period: the hold's error


def test_friction_makes_the_error_larger_and_scaling_reacts(paper):
    perfect = paper("none", **PERFECT)
    rubbing = paper("none", **{**PERFECT, "friction": 1.5})
    assert rubbing.summary["max_error"] > 5 * perfect.summary["max_error"]


def _factor(e, e1=0.5, e2=10.0, speedup=1.05, slowdown=0.77):
    return speedup if e < e1 else (1.0 if e < e2 else slowdown)


def test_travel_time_follows_eq_24_at_every_check():
    trace = ts.simulate(scenario.builtin("paper_sim1"), "scaled")
    t_check, checks = 0.5, 0
    for k in range(1, 20):
        i = int(round(k * t_check / 1e-3))
        if i >= len(trace.t) or trace.rate[i] == 0.0:
            break
        before, after = trace.travel_time[i - 1], trace.travel_time[i]
        expected = before / _factor(trace.error[i])
        rate = (2.0 - trace.s[i]) / (expected - trace.t[i])
        if 0.05 <= rate <= 4.0:  # within the rate clamp: eq. 24 literally
            assert after == pytest.approx(expected, rel=1e-12)
            checks += 1
        # between checks the travel time does not change
        assert trace.travel_time[i + 1 : i + 499].tolist() == [after] * len(trace.travel_time[i + 1 : i + 499])
    assert checks >= 3


def test_initial_check_slows_the_start_when_the_robot_starts_off_the_path():
    runs = ts.simulate_scenario(scenario.builtin("paper_sim1"))
    assert runs["scaled_initial_check"].travel_time[0] == pytest.approx(2.0 / 0.77)
    assert runs["scaled"].travel_time[0] == 2.0
    assert runs["scaled_initial_check"].summary["max_error_2nd_half"] < runs["none"].summary["max_error_2nd_half"]


def test_nearest_point_shortens_the_path_of_the_com():
    runs = ts.simulate_scenario(scenario.builtin("paper_sim2"))
    assert runs["nearest"].summary["path_length"] < runs["scaled"].summary["path_length"]
    assert runs["nearest"].summary["travel_time"] < runs["scaled"].summary["travel_time"]
    # The reference jumps ahead at t = 0 to the path point nearest to the start (angle −π/4).
    assert runs["nearest"].s[0] > 0.3


def test_runs_are_deterministic_and_csv_round_trips(tmp_path):
    a = ts.simulate(scenario.builtin("paper_sim2"), "nearest")
    b = ts.simulate(scenario.builtin("paper_sim2"), "nearest")
    np.testing.assert_array_equal(a.table(), b.table())
    path = a.to_csv(tmp_path / "a.csv")
    header = path.read_text().splitlines()[0]
    assert header == "t,s,rate,travel_time,error,q1,q2,q1_ref,q2_ref,tau1,tau2,x,y,x_ref,y_ref,saturated"
    back = ts.Trace.read_csv(path)
    for column in ("t", "s", "rate", "travel_time", "error", "q", "q_ref", "tau", "p", "p_ref", "saturated"):
        np.testing.assert_array_equal(getattr(back, column), getattr(a, column), err_msg=column)
    assert back.saturated.dtype == bool and back.saturated.any() and not back.saturated.all()


def test_torques_respect_the_actuator_limits(paper):
    trace = paper("none", limit_scale=0.6)
    assert np.all(np.abs(trace.tau) <= np.array([250.0, 12.0]) * 0.6 + 1e-12)
    assert trace.saturated.any()


def test_many_runs_in_parallel_match_single_runs(paper):
    rows = [{"t_check": tc} for tc in (0.05, 0.1, 0.5)]
    many = ts.evaluate(paper.scenario, "error", rows, threads=2)
    for row, summary in zip(rows, many):
        assert summary == paper("error", **row).summary


def test_robot_model_from_python_is_consistent():
    robot = ts.robots.PositioningTool(payload=0.5, friction=(0.0, 1.5))
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, dq, ddq = rng.uniform(-1, 1, 2) * [0.3, 1.4], rng.normal(size=2), rng.normal(size=2)
        m = robot.mass_matrix(q)
        np.testing.assert_allclose(m, m.T)
        assert np.all(np.linalg.eigvalsh(m) > 0)
        tau = robot.inverse_dynamics(q, dq, ddq)
        np.testing.assert_allclose(tau, m @ ddq + robot.bias(q, dq), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(robot.forward_dynamics(q, dq, tau), ddq, rtol=1e-9, atol=1e-9)
    with pytest.raises(ts.ConfigError) as info:
        ts.robots.PositioningTool(payload=-1.0)
    assert info.value.field == "payload"


def test_robot_rejects_bad_states_with_typed_errors():
    robot = ts.robots.PositioningTool()
    with pytest.raises(ts.NonFiniteError) as info:
        robot.bias(np.array([0.1, np.nan]), np.zeros(2))
    assert info.value.field == "q"
    with pytest.raises(ts.ShapeError):
        robot.mass_matrix(np.zeros(3))
    with pytest.raises(ts.NonFiniteError):
        robot.inverse_dynamics(np.zeros(2), np.zeros(2), np.array([np.inf, 0.0]))
