"""Long simulations from Python: Ctrl-C stops one mid-run (KeyboardInterrupt), and a run too long
for its trace is refused up front, naming ``max_time``."""

import signal
import subprocess
import sys
import time

import pytest

from trajscale import ConfigError, _core

# 2·10⁷ ticks (2·10⁴ s at 1 kHz): several seconds of wall time even at full speed.
LONG_RUN = "from trajscale import _core; print('started', flush=True); _core.simulate_paper({'timing': 'none', 'extra_time': 2e4})"


def test_ctrl_c_interrupts_a_long_run():
    proc = subprocess.Popen([sys.executable, "-c", LONG_RUN], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "started"
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        sent = time.perf_counter()
        _, err = proc.communicate(timeout=60)
        stopped_after = time.perf_counter() - sent
    finally:
        proc.kill()
    assert proc.returncode != 0
    assert "KeyboardInterrupt" in err and "interrupted at t =" in err, err
    # The hook is polled every 1000 ticks (well under a millisecond): the run stops at once,
    # long before its 2·10⁴ s could be simulated.
    assert stopped_after < 3.0, stopped_after


def test_a_run_beyond_the_tick_limit_is_refused_naming_max_time():
    with pytest.raises(ConfigError) as info:
        _core.simulate_paper({"timing": "none", "extra_time": 1e6})
    assert info.value.field == "max_time" and "dt" in str(info.value)
