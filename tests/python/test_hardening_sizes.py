"""Issue 8.1, no abort on a size: every size a user gives the bindings is bounded by a documented
limit or allocated fallibly, and a size that cannot be met is a typed error naming the field.

Each case runs in a subprocess with a timeout: before the fix they aborted the interpreter (an
allocation of terabytes) or ran for minutes, which must fail the test, not kill the suite.
"""

import subprocess
import sys
import textwrap

import pytest

PRELUDE = """
import numpy as np, trajscale as ts
def scaler(duration=1.0):
    return ts.TimeScaler(duration, 0.05, ts.SemiConstant(0.5, 10.0, 1.05, 0.77), initial_check=True)
def expect(error_type, field, action):
    try:
        action()
    except error_type as err:
        assert getattr(err, "field", field) == field, (err, getattr(err, "field", None))
        print("OK", type(err).__name__, err)
    else:
        raise SystemExit("no error")
"""


def run(body: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    code = PRELUDE + textwrap.dedent(body)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)


def assert_typed_error(body: str):
    result = run(body)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.startswith("OK"), result.stdout + result.stderr
    assert "panicked" not in result.stderr


def test_a_huge_nearest_grid_is_a_config_error_naming_samples():
    assert_typed_error('expect(ts.ConfigError, "samples", lambda: ts.Nearest(samples=10**12))')


@pytest.mark.parametrize("samples", [-1, 0, 1, 10**9, 10**30, 1.5, "many"])
def test_every_bad_nearest_sample_count_names_samples(samples):
    assert_typed_error(f'expect(ts.ConfigError, "samples", lambda: ts.Nearest(samples={samples!r}))')


def test_the_largest_nearest_grid_is_built():
    result = run("""
        path = ts.Quintic([0.0], [1.0], 1.0)
        tracking = ts.TrackingScaler(path, scaler(), ts.JointError(1.0), nearest=ts.Nearest(samples=1_000_000))
        tracking.update(0.0, [0.3])
        # the nearest point of q = 0.3 on the quintic 10s³ − 15s⁴ + 6s⁵: its root, by scipy
        from scipy.optimize import brentq
        print(abs(tracking.s - brentq(lambda s: 10 * s**3 - 15 * s**4 + 6 * s**5 - 0.3, 0, 1)) < 1e-6)
    """)
    assert result.stdout.strip() == "True", result.stdout + result.stderr


@pytest.mark.parametrize("dof", [0, -1, 10**12, 2**16 + 1, "two"])
def test_a_python_path_with_an_impossible_dof_is_a_config_error_naming_dof(dof):
    assert_typed_error(f"""
        class P:
            duration = 1.0
            dof = {dof!r}
            def eval(self, s):
                return [0.0], [0.0], [0.0]
        expect(ts.ConfigError, "dof", lambda: ts.TrackingScaler(P(), scaler(), ts.JointError(1.0)))
    """)


@pytest.mark.parametrize("dim", [0, -3, 10**12])
def test_a_callable_task_map_with_an_impossible_dim_is_a_config_error_naming_dim(dim):
    assert_typed_error(f'expect(ts.ConfigError, "dim", lambda: ts.TaskError(lambda q: q, 1.0, dim={dim}))')


def test_a_native_map_with_a_contradicting_dim_is_a_shape_error():
    assert_typed_error('expect(ts.ShapeError, "dim", lambda: ts.TaskError(ts.robots.arm_com_map(), 0.08, dim=3))')


def test_a_huge_paper_path_is_a_config_error():
    assert_typed_error('expect(ts.ConfigError, "n", lambda: ts._core.paper_joint_path(10**12))')


def test_sampling_more_points_than_memory_holds_is_a_memory_error_naming_s():
    # A broadcast view: 10^15 samples that take no memory as input, but 3 · 10^15 · dof outputs.
    assert_typed_error("""
        path = ts.Quintic(np.zeros(2), np.ones(2), 1.0)
        s = np.lib.stride_tricks.as_strided(np.zeros(1), shape=(10**15,), strides=(0,))
        def sample():
            try:
                path.sample(s)
            except MemoryError as err:
                assert "`s`" in str(err), err
                raise ts.ConfigError("s") from err
        expect(ts.ConfigError, "s", sample)
    """)
