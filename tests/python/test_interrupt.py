"""Long simulations from Python: Ctrl-C stops one mid-run (KeyboardInterrupt) within a second,
and a run too long for its trace is refused before it starts, naming the key."""

import signal
import subprocess
import sys
import time

import pytest

from trajscale import ScenarioError, scenario

# About 9·10⁶ ticks (9000 s at 1 kHz) of the Panda: many seconds of wall time even at full speed.
LONG_RUN = (
    "from trajscale import scenario, simulation; s = scenario.builtin('panda_circle'); print('started', flush=True); "
    "simulation.simulate(s, 'semi_constant', {'sim.extra_time': 9000.0})"
)


def test_ctrl_c_interrupts_a_long_run_within_a_second():
    proc = subprocess.Popen([sys.executable, "-c", LONG_RUN], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "started"
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        sent = time.perf_counter()
        _, err = proc.communicate(timeout=60)
        stopped_after = time.perf_counter() - sent
    finally:
        proc.kill()
    assert proc.returncode != 0
    assert "KeyboardInterrupt" in err and "panicked" not in err, err
    # Within a second on an idle core (signals are looked at every 50 ms, the run's hook every 1000
    # ticks); 5 s leaves room for a loaded machine, while a run that ignored it would go on for hours.
    assert stopped_after < 5.0, stopped_after


def test_a_run_beyond_the_tick_limit_is_refused_naming_the_key():
    loaded = scenario.builtin("paper_sim2")
    with pytest.raises(ScenarioError) as info:
        loaded.check("none", [{"sim.extra_time": 1e6}])
    assert info.value.field == "sim.extra_time" and "control ticks" in str(info.value)
    with pytest.raises(ScenarioError) as info:
        loaded.check("scaled", [{"min_rate": 1e-300, "e2": 0.6}])
    assert info.value.field == "scaler.min_rate" and "could last" in str(info.value)
