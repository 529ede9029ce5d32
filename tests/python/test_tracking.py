"""TrackingScaler from Python: errors, derivatives, finishing, nearest point."""

import math

import numpy as np
import pytest

import trajscale as ts

SEMI = ts.SemiConstant(0.5, 10.0, 1.05, 0.77)


def spline():
    times = np.array([0.0, 0.5, 1.2, 2.0])
    points = np.array([[0.0, 0.0], [0.3, 0.8], [1.0, 0.2], [1.5, 1.0]])
    return ts.Spline(times, points)


def test_joint_error_is_percent_of_scale_at_the_check():
    tracking = ts.TrackingScaler(spline(), ts.TimeScaler(2.0, 0.5, SEMI), ts.JointError(0.5))
    q_ref, _, _ = spline().eval(0.5)
    tracking.update(0.5, q_ref + np.array([0.03, 0.04]))
    assert tracking.checked
    assert tracking.last_error == pytest.approx(100 * 0.05 / 0.5)


def test_reference_derivatives_match_finite_differences_between_checks():
    tracking = ts.TrackingScaler(spline(), ts.TimeScaler(2.0, 0.5, SEMI), ts.JointError(1.0))
    tracking.update(0.5, np.full(2, 5.0))  # a large error: slows down
    h, t = 1e-4, 0.7
    refs = [tracking.update(t + k * h, np.zeros(2)) for k in (-1, 0, 1)]
    (qm, _, _), (q0, dq0, ddq0), (qp, _, _) = refs
    np.testing.assert_allclose(dq0, (qp - qm) / (2 * h), rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(ddq0, (qp - 2 * q0 + qm) / h**2, rtol=1e-4, atol=1e-5)


def test_finished_motion_holds_the_end_point_at_rest():
    tracking = ts.TrackingScaler(spline(), ts.TimeScaler(2.0, 0.5, SEMI), ts.JointError(1.0))
    q_ref, dq_ref, ddq_ref = tracking.update(10.0, np.zeros(2))
    assert tracking.finished
    np.testing.assert_allclose(q_ref, [1.5, 1.0])
    assert not dq_ref.any() and not ddq_ref.any()


def test_nan_measurement_is_a_large_error():
    tracking = ts.TrackingScaler(spline(), ts.TimeScaler(2.0, 0.5, SEMI), ts.JointError(1.0))
    refs = tracking.update(0.5, np.array([np.nan, 0.0]))
    assert all(np.isfinite(r).all() for r in refs)
    assert tracking.travel_time == pytest.approx(2.0 / 0.77)


def test_nearest_point_on_a_circle_in_task_space():
    # Joint path: the angle along a unit circle; the task map puts it in the plane.
    path = ts.Quintic(np.array([0.0]), np.array([math.pi]), 2.0)
    circle = ts.TaskError(lambda q: [math.cos(q[0]), math.sin(q[0])], 1.0, dim=2)
    tracking = ts.TrackingScaler(path, ts.TimeScaler(2.0, 0.5, SEMI, initial_check=True), circle, nearest=ts.Nearest())
    angle = math.pi / 2  # the robot sits at the top, at 1.2 times the radius
    tracking.update(0.0, np.array([angle * 1.0]), point=np.array([0.0, 1.2]))
    assert tracking.last_error == pytest.approx(20.0, rel=1e-6)
    assert tracking.s == pytest.approx(1.0, abs=1e-6)  # the quintic passes π/2 at s = T/2


def test_wrong_size_measurement_raises_shape_error():
    tracking = ts.TrackingScaler(spline(), ts.TimeScaler(2.0, 0.5, SEMI), ts.JointError(1.0))
    with pytest.raises(ts.ShapeError) as info:
        tracking.update(0.1, np.zeros(3))
    assert info.value.field == "q"


def test_duration_mismatch_is_a_config_error():
    with pytest.raises(ts.ConfigError) as info:
        ts.TrackingScaler(spline(), ts.TimeScaler(3.0, 0.5, SEMI), ts.JointError(1.0))
    assert info.value.field == "duration"
