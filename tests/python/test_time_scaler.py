"""The scalar-error TimeScaler from Python: hand-worked cases and hypothesis invariants."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import trajscale as ts

SEMI = ts.SemiConstant(0.5, 10.0, 1.05, 0.77)


def test_constant_large_error_divides_travel_time_by_slowdown_each_check():
    scaler = ts.TimeScaler(2.0, 0.1, SEMI)
    for k in range(1, 6):
        scaler.update(k * 0.1, 50.0)
        assert scaler.checked
        assert scaler.travel_time == pytest.approx(2.0 / 0.77**k, rel=1e-12)


def test_map_at_a_check_matches_eqs_28_29():
    scaler = ts.TimeScaler(2.0, 0.5, SEMI)
    scaler.update(0.5, 0.0)  # speed-up: T_new = 2 / 1.05
    t_c, s_c, t_new = 0.5, 0.5, 2.0 / 1.05
    a = (2.0 - s_c) / (t_new - t_c)
    b = (t_new * s_c - 2.0 * t_c) / (t_new - t_c)
    assert scaler.rate == pytest.approx(a, rel=1e-12)
    assert scaler.offset == pytest.approx(b, rel=1e-12, abs=1e-15)
    assert scaler.update(0.75, 0.0) == pytest.approx(a * 0.75 + b, rel=1e-12)


def test_initial_check_never_shortens_the_motion():
    scaler = ts.TimeScaler(2.0, 0.5, SEMI, initial_check=True)
    scaler.update(0.0, 0.0)  # a tiny error asks for a speed-up; refused at t = 0
    assert scaler.checked
    assert scaler.travel_time == 2.0
    scaler = ts.TimeScaler(2.0, 0.5, SEMI, initial_check=True)
    scaler.update(0.0, 20.0)
    assert scaler.travel_time == pytest.approx(2.0 / 0.77)


def test_check_at_multiple_of_t_check_accumulated_in_floating_point_fires():
    scaler = ts.TimeScaler(2.0, 0.1, SEMI)
    t, fired = 0.0, []
    for _ in range(1000):
        t += 0.001
        scaler.update(t, 50.0)
        if scaler.checked:
            fired.append(t)
    assert len(fired) == 10  # t = 0.1, 0.2, ..., 1.0 each fire once, though 100·0.001 ≠ 0.1 exactly
    assert all(abs(f - 0.1 * (i + 1)) < 1e-9 for i, f in enumerate(fired))


def test_nan_error_slows_down_and_outputs_stay_finite():
    scaler = ts.TimeScaler(2.0, 0.1, SEMI)
    s = scaler.update(0.1, math.nan)
    assert scaler.travel_time == pytest.approx(2.0 / 0.77)
    assert math.isfinite(s) and math.isfinite(scaler.rate)


def test_clock_going_back_is_ignored_and_flagged():
    scaler = ts.TimeScaler(2.0, 0.1, SEMI)
    s1 = scaler.update(0.35, 1.0)
    s2 = scaler.update(0.2, 50.0)
    assert scaler.clock_ignored and scaler.status == ts.Status.CLOCK_IGNORED
    assert s2 == s1
    scaler.update(math.nan, 1.0)
    assert scaler.clock_ignored


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: ts.SemiConstant(0.5, 0.4, 1.05, 0.77), "e2"),
        (lambda: ts.SemiConstant(0.5, 10, 0.9, 0.77), "speedup"),
        (lambda: ts.Hyperbolic(0.0, 0.5, 2.0), "e_ok"),
        (lambda: ts.TimeScaler(-1.0, 0.1, SEMI), "duration"),
        (lambda: ts.TimeScaler(2.0, 0.0, SEMI), "t_check"),
        (lambda: ts.TimeScaler(2.0, 0.1, SEMI, mode="fast"), "mode"),
        (lambda: ts.TimeScaler(2.0, 0.1, SEMI, min_rate=2.0), "min_rate"),
        (lambda: ts.TimeScaler(2.0, 0.1, SEMI, rate_slew=-1.0), "rate_slew"),
    ],
)
def test_invalid_configuration_raises_config_error_naming_the_field(make, field):
    with pytest.raises(ts.ConfigError) as info:
        make()
    assert info.value.field == field
    assert field in str(info.value)
    assert isinstance(info.value, ValueError)


def test_run_matches_per_call_updates():
    t = np.arange(1, 3001) * 1e-3
    errors = np.where(t < 0.2, 20.0, 0.1)
    batch = ts.TimeScaler(2.0, 0.05, SEMI).run(t, errors)
    single = ts.TimeScaler(2.0, 0.05, SEMI)
    s = [single.update(ti, ei) for ti, ei in zip(t, errors)]
    np.testing.assert_array_equal(batch["s"], s)
    assert batch["status"][-1] == ts.Status.FINISHED


errors = st.one_of(
    st.floats(min_value=0.0, max_value=100.0),
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0]),
)


@st.composite
def scalers(draw):
    if draw(st.booleans()):
        e1 = draw(st.floats(0.0, 5.0))
        policy = ts.SemiConstant(e1, e1 + draw(st.floats(0.1, 20.0)), draw(st.floats(1.0, 2.0)), draw(st.floats(0.1, 1.0)))
    else:
        policy = ts.Hyperbolic(draw(st.floats(0.1, 10.0)), draw(st.floats(0.1, 1.0)), draw(st.floats(1.0, 3.0)))
    duration = draw(st.floats(0.2, 5.0))
    kwargs = dict(
        mode=draw(st.sampled_from(["total", "remaining", "absolute"])),
        initial_check=draw(st.booleans()),
        min_rate=draw(st.floats(0.05, 1.0)),
        max_rate=draw(st.floats(1.0, 4.0)),
        rate_slew=draw(st.one_of(st.none(), st.floats(0.5, 50.0))),
    )
    return ts.TimeScaler(duration, draw(st.floats(0.01, 0.5)), policy, **kwargs), kwargs


@given(scalers(), st.lists(errors, min_size=1, max_size=50), st.floats(0.001, 0.05))
def test_invariants_over_random_configurations(made, error_seq, dt):
    scaler, kwargs = made
    T, min_rate = scaler.duration, kwargs["min_rate"]
    t, s_prev, k = 0.0, 0.0, 0
    while True:
        s = scaler.update(t, error_seq[k % len(error_seq)])
        assert math.isfinite(s) and math.isfinite(scaler.rate) and math.isfinite(scaler.travel_time)
        assert 0.0 <= s <= T
        assert s >= s_prev
        assert scaler.rate == 0.0 or min_rate - 1e-12 <= scaler.rate <= kwargs["max_rate"] + 1e-12
        if scaler.finished:
            break
        # The rate never falls below min_rate (it starts at 1 ≥ min_rate), so s ≥ min_rate·t:
        # a motion still running at t has t < T / min_rate.
        assert t < T / min_rate + 1e-9
        s_prev, t, k = s, t + dt, k + 1
