"""The governed rate is a scenario setting like any other: a sweep over ``scaler.rate_accel``
runs, and every run's trace keeps ``|s̈| ≤ rate_accel``, computed here from its ``rate`` column."""

import numpy as np

from trajscale import _core, scenario, sweep

ACCELS = [0.5, 2.0]
JERK = 20.0


def test_a_sweep_over_rate_accel_runs_and_each_trace_respects_its_bound(tmp_path):
    results = sweep.run("paper_sim2", {"rate_accel": ACCELS, "rate_jerk": [JERK]}, tmp_path, run_name="scaled", progress=False, echo=False)
    assert sorted(r["params"]["rate_accel"] for r in results) == ACCELS
    assert all(r["status"] == "ok" and r["finished"] for r in results), results
    times = {r["params"]["rate_accel"]: r["travel_time"] for r in results}
    assert times[0.5] > times[2.0]  # a gentler rate takes longer to reach the same decisions
    loaded = scenario.builtin("paper_sim2")
    for accel in ACCELS:
        trace, _ = loaded.simulate("scaled", None, {"rate_accel": accel, "rate_jerk": JERK})
        t, rate = np.asarray(trace["t"]), np.asarray(trace["rate"])
        assert rate[0] < 0.1  # the governed rate starts from rest
        s_ddot = np.diff(rate) / np.diff(t)
        assert np.max(np.abs(s_ddot)) <= accel * (1 + 1e-6), (accel, np.max(np.abs(s_ddot)))
        assert np.max(np.abs(s_ddot)) >= 0.5 * accel  # and uses it: the bound is the one that acts
    # Python's key table names the governed rate's keys.
    assert _core.SCALER_KEYS["rate_accel"] == "scaler.rate_accel" and _core.SCALER_KEYS["rate_jerk"] == "scaler.rate_jerk"
