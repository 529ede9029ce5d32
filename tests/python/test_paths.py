"""Paths from Python: closed forms, waypoints, user-defined paths and typed errors."""

import numpy as np
import pytest

import trajscale as ts


def test_quintic_matches_its_closed_form():
    q0, q1, T = np.array([0.0, 1.0]), np.array([2.0, -1.0]), 2.0
    path = ts.Quintic(q0, q1, T)
    for s in np.linspace(0, T, 11):
        tau = s / T
        blend = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        dblend = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T
        ddblend = (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2
        q, dq, ddq = path.eval(s)
        np.testing.assert_allclose(q, q0 + (q1 - q0) * blend, atol=1e-12)
        np.testing.assert_allclose(dq, (q1 - q0) * dblend, atol=1e-12)
        np.testing.assert_allclose(ddq, (q1 - q0) * ddblend, atol=1e-10)


def test_spline_passes_through_waypoints_and_rests_at_the_ends():
    times = np.array([0.0, 0.4, 1.1, 2.0])
    points = np.array([[0.0, 1.0, 0.0], [1.0, 0.5, -1.0], [0.5, 0.2, 0.3], [2.0, 0.0, 1.0]])
    path = ts.Spline(times, points)
    q, dq, _ = path.sample(times)
    np.testing.assert_allclose(q, points, atol=1e-12)
    np.testing.assert_allclose(dq[[0, -1]], 0.0, atol=1e-12)


def test_sampled_path_reproduces_a_cubic_exactly():
    s = np.linspace(0, 1, 5)
    f = lambda x: np.stack([x**3 - x, 2 * x**2], axis=1)
    df = lambda x: np.stack([3 * x**2 - 1, 4 * x], axis=1)
    ddf = lambda x: np.stack([6 * x, 4 + 0 * x], axis=1)
    path = ts.Sampled(s, f(s), df(s), ddf(s))
    x = np.linspace(0, 1, 37)
    q, dq, ddq = path.sample(x)
    np.testing.assert_allclose(q, f(x), atol=1e-12)
    np.testing.assert_allclose(dq, df(x), atol=1e-11)
    np.testing.assert_allclose(ddq, ddf(x), atol=1e-9)


@pytest.mark.parametrize(
    "make, error, field",
    [
        (lambda: ts.Spline(np.array([0.0, 1.0, 1.0]), np.zeros((3, 2))), ts.ConfigError, "times"),
        (lambda: ts.Spline(np.array([0.0]), np.zeros((1, 2))), ts.ConfigError, "times"),
        (lambda: ts.Spline(np.array([0.0, 1.0]), np.zeros((3, 2))), ts.ShapeError, "points"),
        (lambda: ts.Spline(np.array([0.0, np.nan]), np.zeros((2, 2))), ts.NonFiniteError, "times"),
        (lambda: ts.Quintic(np.zeros(2), np.array([0.0, np.inf]), 1.0), ts.NonFiniteError, "q1"),
        (lambda: ts.Spline(np.array([0.0, 1.0]), np.zeros((2, 2)), boundary="loose"), ts.ConfigError, "boundary"),
    ],
)
def test_bad_paths_raise_typed_errors(make, error, field):
    with pytest.raises(error) as info:
        make()
    assert info.value.field == field


class LinePath:
    """A user-defined path: q = v·s in joint space."""

    duration = 2.0
    dof = 2

    def eval(self, s):
        v = np.array([1.0, -0.5])
        return v * s, v, np.zeros(2)


def test_user_path_drives_the_tracking_scaler():
    scaler = ts.TimeScaler(2.0, 0.5, ts.SemiConstant(0.5, 10.0, 1.05, 0.77))
    tracking = ts.TrackingScaler(LinePath(), scaler, ts.JointError(1.0))
    q_ref, dq_ref, ddq_ref = tracking.update(0.25, np.zeros(2))
    np.testing.assert_allclose(q_ref, [0.25, -0.125])
    np.testing.assert_allclose(dq_ref, [1.0, -0.5])
    np.testing.assert_allclose(ddq_ref, 0.0)
