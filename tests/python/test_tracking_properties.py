"""Hypothesis invariants of the tracking form: on random spline paths with random (also
non-finite) measurements, s never decreases, the motion ends, every output is finite, and the
position reference moves continuously (no jump at the checks)."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import trajscale as ts

readings = st.one_of(st.floats(-2.0, 2.0), st.sampled_from([math.nan, math.inf, -math.inf]))


@st.composite
def setups(draw):
    n = draw(st.integers(2, 6))
    steps = draw(st.lists(st.floats(0.1, 1.0), min_size=n - 1, max_size=n - 1))
    times = np.concatenate([[0.0], np.cumsum(steps)])
    points = np.array(draw(st.lists(st.lists(st.floats(-1.0, 1.0), min_size=2, max_size=2), min_size=n, max_size=n)))
    path = ts.Spline(times, points)
    policy = ts.SemiConstant(0.5, 10.0, draw(st.floats(1.0, 1.5)), draw(st.floats(0.3, 1.0)))
    scaler = ts.TimeScaler(
        path.duration,
        draw(st.floats(0.02, 0.3)),
        policy,
        mode=draw(st.sampled_from(["total", "remaining", "absolute"])),
        initial_check=draw(st.booleans()),
        rate_slew=draw(st.one_of(st.none(), st.floats(1.0, 20.0))),
    )
    return path, scaler


@given(setups(), st.lists(readings, min_size=1, max_size=40))
def test_tracking_invariants(setup, noise):
    path, scaler = setup
    tracking = ts.TrackingScaler(path, scaler, ts.JointError(0.2))
    dt = 0.01
    grid = np.linspace(0.0, path.duration, 2001)
    speed = np.abs(path.sample(grid)[1]).max() * 1.05 + 1e-9  # bound on |θ'| (the spline between samples)
    t, s_prev, q_prev, k = 0.0, 0.0, None, 0
    while not tracking.finished:
        q_meas = path.eval(tracking.s)[0] + noise[k % len(noise)]
        q_ref, dq_ref, ddq_ref = tracking.update(t, q_meas)
        assert np.isfinite(q_ref).all() and np.isfinite(dq_ref).all() and np.isfinite(ddq_ref).all()
        assert s_prev <= tracking.s <= path.duration
        if q_prev is not None:  # |Δq_ref| ≤ max|θ'|·Δs and Δs ≤ max_rate·dt: no jumps at checks
            assert np.abs(q_ref - q_prev).max() <= speed * 4.0 * dt + 1e-12
        s_prev, q_prev, t, k = tracking.s, q_ref, t + dt, k + 1
        assert t <= path.duration / 0.05 + dt  # finished by T_orig / min_rate
