"""Issue 8.4, never a silent wrong result: a Python path object or task map that fails makes
`update` raise (the original exception chained), `update_into` checks every argument before it
ticks, and extreme but finite inputs give an error at construction or finite outputs."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import trajscale as ts

POLICY = ts.SemiConstant(0.5, 10.0, 1.05, 0.77)


def scaler(duration=2.0, **kw):
    return ts.TimeScaler(duration, 0.05, POLICY, initial_check=True, **kw)


class LinePath:
    """A Python path object: q = (s, 2s), a straight line."""

    duration = 2.0
    dof = 2

    def eval(self, s):
        return np.array([s, 2 * s]), np.array([1.0, 2.0]), np.zeros(2)


class Broken(LinePath):
    def __init__(self, returns):
        self.returns = returns

    def eval(self, s):
        if isinstance(self.returns, BaseException):
            raise self.returns
        return self.returns


def test_a_python_path_that_raises_makes_update_raise_with_its_exception_chained():
    boom = RuntimeError("boom")
    tracking = ts.TrackingScaler(Broken(boom), scaler(), ts.JointError(1.0))
    with pytest.raises(ts.CallbackError) as info:
        tracking.update(0.0, [0.0, 0.0])
    assert info.value.__cause__ is boom
    assert info.value.field == "eval"


@pytest.mark.parametrize(
    "returns, error",
    [
        (([0.0], [0.0], [0.0]), ts.ShapeError),  # too short
        ((np.zeros((2, 2)), np.zeros(2), np.zeros(2)), ts.ShapeError),  # 2-D
        ((np.zeros(2), np.zeros(2)), ts.CallbackError),  # two arrays, not three
        (([np.nan, 0.0], [0.0, 0.0], [0.0, 0.0]), ts.NonFiniteError),
        (([0.0, 0.0], [np.inf, 0.0], [0.0, 0.0]), ts.NonFiniteError),
        ((["a", "b"], [0.0, 0.0], [0.0, 0.0]), TypeError),
        (None, ts.CallbackError),
    ],
)
def test_a_python_path_returning_the_wrong_thing_makes_update_raise(returns, error):
    tracking = ts.TrackingScaler(Broken(returns), scaler(), ts.JointError(1.0))
    with pytest.raises(error):
        tracking.update(0.0, [0.0, 0.0])


def test_a_python_path_that_fails_while_the_nearest_grid_is_built_fails_the_constructor():
    boom = ValueError("bad s")
    with pytest.raises(ts.CallbackError) as info:
        ts.TrackingScaler(Broken(boom), scaler(), ts.JointError(1.0), nearest=ts.Nearest())
    assert info.value.__cause__ is boom


def test_a_task_map_that_raises_makes_update_raise_with_its_exception_chained():
    boom = ZeroDivisionError("map")

    def task_map(q):
        raise boom

    tracking = ts.TrackingScaler(LinePath(), scaler(), ts.TaskError(task_map, 1.0, dim=2))
    with pytest.raises(ts.CallbackError) as info:
        tracking.update(0.0, [0.0, 0.0])  # the initial check maps q
    assert info.value.__cause__ is boom
    assert info.value.field == "map"


@pytest.mark.parametrize(
    "point, error",
    [([1.0], ts.ShapeError), ([np.nan, 0.0], ts.NonFiniteError), ("xy", TypeError), (None, ts.ShapeError)],
)
def test_a_task_map_returning_the_wrong_thing_makes_update_raise(point, error):
    tracking = ts.TrackingScaler(LinePath(), scaler(), ts.TaskError(lambda q: point, 1.0, dim=2))
    with pytest.raises(error):
        tracking.update(0.0, [0.0, 0.0])


def test_a_working_python_task_map_gives_the_error_by_hand():
    # map q -> (q1 + q2, 0): at s = 0 the reference maps to 0; measured (0.3, 0.1) maps to 0.4.
    tracking = ts.TrackingScaler(LinePath(), scaler(), ts.TaskError(lambda q: [q[0] + q[1], 0.0], 0.5, dim=2))
    tracking.update(0.0, np.array([0.3, 0.1]))
    assert tracking.last_error == pytest.approx(100 * 0.4 / 0.5)


def test_a_task_map_of_dimension_zero_is_refused():
    with pytest.raises(ts.ConfigError) as info:
        ts.TaskError(lambda q: [], 1.0, dim=0)
    assert info.value.field == "dim"


def twin():
    path = ts.Quintic([0.0, 0.0], [1.0, 0.5], 2.0)
    return ts.TrackingScaler(path, scaler(), ts.JointError(0.1))


GOOD = np.zeros(2)


@pytest.mark.parametrize(
    "args, error",
    [
        ((GOOD, GOOD.copy(), GOOD.copy(), np.zeros(3)), ts.ShapeError),
        ((GOOD, GOOD.copy(), np.zeros(2, np.float32), GOOD.copy()), TypeError),
        ((GOOD, [0.0, 0.0], GOOD.copy(), GOOD.copy()), TypeError),
        ((GOOD, np.zeros((2, 1)), GOOD.copy(), GOOD.copy()), TypeError),
        ((np.zeros(3), GOOD.copy(), GOOD.copy(), GOOD.copy()), ts.ShapeError),
        ((GOOD, GOOD.copy(), GOOD.copy(), np.zeros(2)[:]), None),  # a good call, for reference
    ],
)
def test_update_into_checks_every_argument_before_it_ticks(args, error):
    tracking, untouched = twin(), twin()
    tracking.update(0.0, [0.0, 0.0])
    untouched.update(0.0, [0.0, 0.0])
    if error is None:
        tracking.update_into(0.5, *args)
        untouched.update(0.5, [0.0, 0.0])
    else:
        with pytest.raises(error):
            tracking.update_into(0.5, *args)
    # The failed call changed nothing: the next tick is the untouched twin's.
    assert (tracking.s, tracking.rate, tracking.travel_time) == (untouched.s, untouched.rate, untouched.travel_time)
    assert [a.tolist() for a in tracking.update(1.0, [0.1, 0.1])] == [a.tolist() for a in untouched.update(1.0, [0.1, 0.1])]


def test_update_into_refuses_a_read_only_output_before_it_ticks():
    tracking = twin()
    frozen = np.zeros(2)
    frozen.setflags(write=False)
    with pytest.raises(TypeError, match="read-only"):
        tracking.update_into(0.0, GOOD, np.zeros(2), frozen, np.zeros(2))
    assert tracking.s == 0.0 and not tracking.checked


def test_update_into_may_write_into_its_own_input():
    # q and q_ref the same array: the input is read before any output is written.
    tracking, twin_tracking = twin(), twin()
    q = np.array([0.01, 0.02])
    expected = twin_tracking.update(0.3, q.copy())
    dq, ddq = np.zeros(2), np.zeros(2)
    tracking.update_into(0.3, q, q, dq, ddq)
    assert q.tolist() == expected[0].tolist() and dq.tolist() == expected[1].tolist()


def test_nan_times_in_a_path_call_are_errors_not_the_start():
    path = ts.Quintic([0.0], [1.0], 1.0)
    with pytest.raises(ts.NonFiniteError):
        path.eval(float("nan"))
    with pytest.raises(ts.NonFiniteError) as info:
        path.sample([0.1, np.nan])
    assert info.value.field == "s"


EXTREME = st.sampled_from([1e-300, 1e-30, 1e-9, 1e-3, 1.0, 1e3, 1e9, 1e30, 1e300, 1.7e308])
SIGNED = st.builds(lambda m, s: m * s, EXTREME, st.sampled_from([-1.0, 1.0]))


@given(times=st.lists(EXTREME, min_size=2, max_size=5, unique=True), values=st.lists(SIGNED, min_size=5, max_size=5))
def test_an_extreme_spline_is_refused_or_evaluates_finitely(times, values):
    times = np.sort(np.cumsum(times))
    assume(np.all(np.diff(times) > 0) and np.all(np.isfinite(times)))
    points = np.array(values[: len(times)])[:, None]
    try:
        path = ts.Spline(times, points)
    except ts.TrajscaleError:
        return
    s = np.linspace(0.0, path.duration, 33)
    for array in path.sample(s):
        assert np.all(np.isfinite(array))


@given(
    duration=EXTREME,
    t_check=EXTREME,
    clock=EXTREME,
    max_rate=st.sampled_from([1.0, 4.0, 1e300]),
    slew=st.sampled_from([None, 1e-300, 1.0, 1e300]),
    mode=st.sampled_from(["total", "remaining", "absolute"]),
    measured=st.lists(SIGNED, min_size=5, max_size=5),
)
def test_extreme_times_and_values_are_refused_or_give_finite_outputs(
    duration, t_check, clock, max_rate, slew, mode, measured
):
    try:
        time_scaler = ts.TimeScaler(duration, t_check, POLICY, mode=mode, initial_check=True, rate_slew=slew,
                                    max_rate=max_rate)
        tracking = ts.TrackingScaler(ts.Quintic([0.0], [1.0], duration), time_scaler, ts.JointError(1.0))
    except ts.TrajscaleError:
        return
    for k, q in enumerate(measured):
        try:
            q_ref, dq_ref, ddq_ref = tracking.update(clock * k / 2, [q])
        except ts.NonFiniteError:
            # an overflowing reference is reported, never handed out
            return
        outputs = [tracking.s, tracking.rate, tracking.offset, tracking.travel_time, *q_ref, *dq_ref, *ddq_ref]
        assert all(math.isfinite(v) for v in outputs), outputs
        assert not math.isnan(tracking.last_error) or not tracking.checked  # inf only past the float range
