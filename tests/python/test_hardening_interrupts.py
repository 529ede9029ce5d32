"""Issue 8.2, Ctrl-C always works: long calls of the bindings answer SIGINT within a second with a
plain ``KeyboardInterrupt`` (no panic text, nothing swallowed).

Each case is a script run in a subprocess that prints READY when its long call starts; the test
then sends SIGINT and requires the process to exit within a second with ``KeyboardInterrupt`` in
its stderr. Before the fix, the slow Python path's interrupt was printed and swallowed, and the
loop ran on until the test's timeout.
"""

import signal
import subprocess
import sys
import textwrap
import time

import pytest

PRELUDE = """
import sys, time
import numpy as np, trajscale as ts

class SlowPath:
    \"\"\"A Python path object that takes 1 ms per evaluation.\"\"\"
    duration = 1e6
    dof = 2
    def eval(self, s):
        time.sleep(1e-3)
        return np.array([s, 0.0]), np.array([1.0, 0.0]), np.zeros(2)

def scaler(duration=1e6):
    return ts.TimeScaler(duration, 0.05, ts.SemiConstant(0.5, 10.0, 1.05, 0.77), initial_check=True)

def ready():
    print("READY", flush=True)
"""


def interrupt(body: str, delay: float = 0.3) -> tuple[subprocess.CompletedProcess, float]:
    """Runs the script, sends SIGINT `delay` s after READY; returns the result and the time
    from SIGINT to exit [s]."""
    code = PRELUDE + textwrap.dedent(body)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.strip() == "READY", line + proc.stderr.read()
        time.sleep(delay)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        try:
            stdout, stderr = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            stdout, stderr = proc.communicate()
            pytest.fail(f"still running 10 s after SIGINT:\n{stderr}")
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr), took


def assert_clean_interrupt(result: subprocess.CompletedProcess, took: float):
    # Within a second on an idle core (signals are looked at every 50 ms); 5 s leaves room for a
    # loaded 2-core machine, while a run that ignored the signal would go on for minutes.
    assert took < 5.0, f"exit {took:.2f} s after SIGINT"
    assert "KeyboardInterrupt" in result.stderr, result.stderr
    assert "panicked" not in result.stderr and "PanicException" not in result.stderr, result.stderr
    assert result.returncode != 0


def test_ctrl_c_stops_a_control_loop_over_a_slow_python_path():
    result, took = interrupt("""
        tracking = ts.TrackingScaler(SlowPath(), scaler(), ts.JointError(1.0))
        q, t = np.zeros(2), 0.0
        ready()
        while True:
            tracking.update(t, q)
            t += 1e-3
    """)
    assert_clean_interrupt(result, took)
    assert result.stderr.count("KeyboardInterrupt") == 1, "the interrupt was printed and swallowed first"


def test_ctrl_c_stops_building_a_nearest_grid_over_a_slow_python_path():
    # 10^5 evaluations of 1 ms: 100 s without a working interrupt.
    result, took = interrupt("""
        ready()
        ts.TrackingScaler(SlowPath(), scaler(), ts.JointError(1.0), nearest=ts.Nearest(samples=100_000))
        print("built")
    """)
    assert_clean_interrupt(result, took)
    assert "built" not in result.stdout


def test_ctrl_c_stops_a_slow_python_task_map():
    result, took = interrupt("""
        def slow_map(q):
            time.sleep(1e-3)
            return q
        path = ts.Quintic([0.0, 0.0], [1.0, 1.0], 1e6)
        ready()
        ts.TrackingScaler(path, scaler(), ts.TaskError(slow_map, 1.0, dim=2), nearest=ts.Nearest(samples=100_000))
    """)
    assert_clean_interrupt(result, took)


def test_an_interrupted_horizon_run_stops_where_it_was():
    # Without a signal check the run completes and only then raises: `s` would reach the end.
    result, took = interrupt("""
        n = 20_000_000
        t = np.arange(n) * 1e-3
        error = np.full(n, 3.0)
        time_scaler = ts.TimeScaler(1e9, 0.05, ts.SemiConstant(0.5, 10.0, 1.05, 0.77))
        ready()
        try:
            time_scaler.run(t, error)
        except KeyboardInterrupt:
            print("early" if time_scaler.s < 0.9 * t[-1] else "late", flush=True)
            raise
    """, delay=0.05)
    assert "early" in result.stdout, result.stdout + result.stderr
    assert_clean_interrupt(result, took)


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="POSIX signals")
def test_repeated_interrupts_during_array_calls_never_panic():
    # Interrupts landing at random points of numpy-heavy calls: each ends the loop cleanly.
    for attempt in range(5):
        result, took = interrupt("""
            path = ts.Spline(np.linspace(0.0, 1e6, 5), np.random.default_rng(0).normal(size=(5, 7)))
            tracking = ts.TrackingScaler(path, scaler(), ts.JointError(1.0))
            q, out = np.zeros(7), [np.zeros(7) for _ in range(3)]
            ready()
            t = 0.0
            while True:
                tracking.update(t, q)
                tracking.update_into(t, q, *out)
                path.sample(np.linspace(0.0, 1e6, 50))
                t += 1e-3
        """, delay=0.05 + 0.023 * attempt)
        assert_clean_interrupt(result, took)


def test_an_interrupt_pending_when_the_first_array_is_made_is_a_keyboard_interrupt_not_a_panic():
    # A simulation runs without the GIL; an interrupt that lands there used to wait until it
    # returned, when its result became the process's first numpy arrays: numpy's lazily loaded
    # API then met the pending interrupt in its loader and rust-numpy panicked. The run is long
    # (2000 s simulated) so the interrupt lands inside it.
    result, _ = interrupt("""
        from trajscale import scenario
        paper = scenario.load("paper_sim2")
        ready()
        paper.simulate("none", overrides={"sim.extra_time": 2000.0})
    """)
    assert "KeyboardInterrupt" in result.stderr, result.stderr
    assert "panicked" not in result.stderr and "PanicException" not in result.stderr, result.stderr
