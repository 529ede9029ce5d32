"""Offline baselines from Python: Hollerbach touches a limit and violates none; TOPP-RA is never
slower than Hollerbach and respects the limits at its grid points."""

import numpy as np
import pytest

import trajscale as ts
from trajscale import baselines

LIMITS = np.array([250.0, 12.0])


@pytest.fixture(scope="module")
def setup():
    return ts.robots.PositioningTool(), ts.robots.paper_task().joint_path()


def peak_ratio(robot, path, samples=4001):
    times = path.knots if samples is None else np.linspace(0, path.duration, samples)
    q, dq, ddq = path.sample(times)
    tau = np.array([robot.inverse_dynamics(*row) for row in zip(q, dq, ddq)])
    return np.max(np.abs(tau) / LIMITS)


def test_hollerbach_touches_a_limit_and_violates_none(setup):
    robot, path = setup
    c, retimed = baselines.hollerbach(robot, path, LIMITS)
    assert retimed.duration == pytest.approx(path.duration / c, rel=1e-12)
    assert peak_ratio(robot, retimed) == pytest.approx(1.0, abs=1e-6)
    # the same path a little faster breaks a limit
    _, faster = baselines.hollerbach(robot, path, LIMITS * 1.01)
    assert peak_ratio(robot, faster) > 1.0


def test_hollerbach_single_joint_by_hand():
    # Only the slider moves (q2 fixed): τ1 = m_total·(c²·θ1'' + g), so the rate is solvable by hand.
    robot = ts.robots.PositioningTool()
    q0, q1, T = np.array([0.0, 0.3]), np.array([0.2, 0.3]), 2.0
    path = ts.Quintic(q0, q1, T)
    mass = robot.mass_matrix(q0)[0, 0]
    static = robot.gravity(q0)[0]
    peak_acc = 0.2 * 10 / np.sqrt(3) / T**2  # max |θ''| of a quintic: Δ·10/(√3·T²)
    limit = 150.0
    c_hand = np.sqrt((limit - static) / (mass * peak_acc))  # upwards acceleration binds first
    c, _ = baselines.hollerbach(robot, path, [limit, 1e3], samples=20001)
    assert c == pytest.approx(c_hand, rel=1e-6)


def test_toppra_is_never_slower_than_hollerbach_and_respects_the_limits(setup):
    robot, path = setup
    c, uniform = baselines.hollerbach(robot, path, LIMITS)
    optimal = baselines.toppra(robot, path, LIMITS)
    assert optimal.duration <= uniform.duration
    # at its grid points (between them the piecewise-constant path acceleration is interpolated)
    assert peak_ratio(robot, optimal.path, samples=None) <= 1.0 + 1e-9
    assert peak_ratio(robot, optimal.path, samples=None) > 0.99  # and it does use the limits


def test_infeasible_limits_are_a_config_error(setup):
    robot, path = setup
    with pytest.raises(ts.ConfigError) as info:
        baselines.hollerbach(robot, path, [50.0, 12.0])  # below the slider's own weight
    assert info.value.field == "torque_limits"
