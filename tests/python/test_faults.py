"""Faults any scenario may have: every method keeps running, outputs stay finite, the motion
finishes, and the trace shows what happened."""

import numpy as np
import pytest

ON_PATH = {"path__paper_circle__start_on_path": True}


def finite(trace):
    return all(np.isfinite(getattr(trace, c)).all() for c in ("s", "rate", "travel_time", "q", "q_ref", "tau", "p", "p_ref"))


def test_sensor_dropout_slows_the_scaler_and_everything_stays_finite(paper):
    trace = paper("error", **ON_PATH, plant__sensor__dropout=[1.0, 1.2])
    assert finite(trace) and trace.summary["finished"]
    during = (trace.t >= 1.0) & (trace.t < 1.2)
    assert np.isnan(trace.error[during]).all()  # the trace shows the failed readings
    checks = [i for i in np.flatnonzero(during) if abs(trace.t[i] / 0.05 - round(trace.t[i] / 0.05)) < 1e-9]
    assert checks
    for i in checks:  # a non-finite error is a large one: the travel time grows by 1/slowdown
        t, s, wanted = trace.t[i], trace.s[i], trace.travel_time[i - 1] / 0.77
        rate = np.clip((2.0 - s) / (wanted - t), 0.05, 4.0)  # up to the rate clamp
        assert trace.travel_time[i] == pytest.approx(t + (2.0 - s) / rate, rel=1e-12)
    first, last = checks[0], checks[-1]
    assert trace.travel_time[last] > 1.5 * trace.travel_time[first - 1]  # four slowdowns: ×1/0.77⁴ ≈ 2.8


def test_measurement_noise_is_seeded_and_reproducible(paper):
    a = paper("error", plant__sensor={"noise_std": 1e-4, "seed": 7})
    b = paper("error", plant__sensor={"noise_std": 1e-4, "seed": 7})
    c = paper("error", plant__sensor={"noise_std": 1e-4, "seed": 8})
    quiet = paper("error")
    np.testing.assert_array_equal(a.table(), b.table())
    assert not np.array_equal(a.table(), c.table())
    assert finite(a) and a.summary["finished"]
    assert a.summary["rms_error"] != quiet.summary["rms_error"]


def test_payload_change_mid_motion_shows_in_the_torque(paper):
    before = paper("error", friction=0.0)
    heavier = paper("error", friction=0.0, plant__payload_change={"t": 1.0, "mass": 1.0})
    assert finite(heavier) and heavier.summary["finished"]
    early = int(round(1.0 / 1e-3))
    np.testing.assert_array_equal(heavier.tau[:early], before.tau[:early])  # identical until the change
    late = slice(early + 200, early + 1000)
    assert np.abs(heavier.tau[late, 0] - before.tau[late, 0]).max() > 5.0  # 1 kg more on the slider: ~10 N


@pytest.mark.parametrize("timing", ["none", "error", "nearest", "hollerbach", "torque_limited"])
def test_every_method_survives_every_fault(paper, timing):
    trace = paper(timing, plant__sensor={"dropout": [0.5, 0.6], "noise_std": 1e-4, "seed": 1}, plant__payload_change={"t": 1.0, "mass": 0.5})
    assert finite(trace)
    assert trace.summary["finished"]
