"""Issue 8.6-8.7, Python conventions: array-likes in, pickle/copy/deepcopy for every class (a
scaler pickled mid-motion resumes identically), thread-sharing documented and enforced, the
TimeScaler given to a TrackingScaler shared (not copied), its path referred to (not copied),
constructors documented with units, the version from the metadata, ``python -m trajscale``."""

import copy
import importlib.metadata
import multiprocessing
import pickle
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import trajscale as ts
from trajscale import _core

POLICY = ts.SemiConstant(0.5, 10.0, 1.05, 0.77)


def motion(nearest=None, error=None, slew=None):
    path = ts.Spline([0.0, 1.0, 2.0], [[0.0, 0.0], [0.5, 0.3], [1.0, 0.5]])
    scaler = ts.TimeScaler(2.0, 0.05, POLICY, initial_check=True, rate_slew=slew)
    return ts.TrackingScaler(path, scaler, error or ts.JointError(0.1), nearest=nearest), scaler


def drive(tracking, start, ticks, lag=0.004):
    """Ticks a lagging stand-in robot; returns every output, bit for bit."""
    out, q = [], tracking.update(start * 1e-3, np.zeros(2))[0] - lag
    for k in range(start + 1, start + ticks):
        q_ref, dq_ref, ddq_ref = tracking.update(k * 1e-3, q)
        out.append((q_ref.tolist(), dq_ref.tolist(), ddq_ref.tolist(), tracking.s, tracking.rate, tracking.last_error))
        q = q_ref - lag * (1 + (k % 7) / 7)
    return out


@pytest.mark.parametrize(
    "q0, q1",
    [
        ([0.0, 1.0], [1.0, 2.0]),  # lists
        (np.array([0, 1]), np.array([1, 2])),  # integers
        (np.array([0.0, 1.0], np.float32), np.array([1.0, 2.0], np.float32)),
        (np.array([0.0, 9.0, 1.0, 9.0])[::2], np.array([[1.0, 2.0]]).T[:, 0]),  # strided views
        (np.array([1.0, 0.0])[::-1], (1.0, 2.0)),  # negative stride, tuple
    ],
)
def test_array_likes_are_read_as_numpy_reads_them(q0, q1):
    path = ts.Quintic(q0, q1, 2.0)
    reference = ts.Quintic(np.array([0.0, 1.0]), np.array([1.0, 2.0]), 2.0)
    assert path.eval(0.7)[0].tolist() == reference.eval(0.7)[0].tolist()
    tracking = ts.TrackingScaler(path, ts.TimeScaler(2.0, 0.05, POLICY), ts.JointError(1.0))
    tracking.update(0.0, q0)


def test_array_likes_work_for_every_array_argument():
    spline = ts.Spline([0, 1, 2], [[0, 0], [1, 2], [2, 3]])
    assert spline.dof == 2 and spline.duration == 2.0
    sampled = ts.Sampled([0, 1], [[0], [1]], [[0], [0]], [[0], [0]])
    assert sampled.sample([0.0, 1.0])[0].tolist() == [[0.0], [1.0]]
    scaler = ts.TimeScaler(1.0, 0.1, POLICY)
    assert scaler.run([0.0, 0.5], [1, 2])["s"].tolist() == [0.0, 0.5]
    assert ts.robots.arm_com_map()([0.3, 0.1]).shape == (2,)


@pytest.mark.parametrize("bad, error", [("abc", TypeError), ([[1.0, 2.0]], ts.ShapeError), (3.0, ts.ShapeError)])
def test_arrays_that_are_not_1d_numbers_are_typed_errors_naming_the_argument(bad, error):
    with pytest.raises(error, match="q0"):
        ts.Quintic(bad, [1.0, 2.0], 1.0)


def every_object():
    tracking, scaler = motion(nearest=ts.Nearest(back=0.1, samples=200))
    return [
        ts.Quintic([0.0, 1.0], [1.0, 0.0], 1.5),
        ts.Spline([0.0, 1.0, 3.0], [[0.0], [1.0], [0.5]], boundary="natural"),
        ts._core.paper_joint_path(41),
        POLICY,
        ts.Hyperbolic(2.0, 0.5, 1.5),
        scaler,
        ts.JointError(0.1),
        ts.TaskError(ts.robots.arm_com_map(), 0.08),
        ts.robots.arm_com_map(),
        ts.Nearest(back=0.2, ahead=1.0, samples=300),
        ts.robots.PositioningTool(payload=0.5, friction=(1.0, 0.2)),
        tracking,
    ]


def same(a, b):
    """Equal in every observable property (numbers bit for bit)."""
    assert type(a) is type(b)
    for name in dir(a):
        if name.startswith("_") or callable(getattr(a, name)):
            continue
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            assert x.tolist() == y.tolist(), name
        elif not (isinstance(x, float) and np.isnan(x) and np.isnan(y)):
            assert x == y or (hasattr(x, "__dict__") is False and type(x) is type(y) and repr(x) == repr(y)), name


@pytest.mark.parametrize("roundtrip", [lambda o: pickle.loads(pickle.dumps(o)), copy.copy, copy.deepcopy])
def test_every_class_survives_pickle_copy_and_deepcopy(roundtrip):
    for original in every_object():
        clone = roundtrip(original)
        same(original, clone)
    path = ts.Spline([0.0, 1.0, 3.0], [[0.0], [1.0], [0.5]])
    assert roundtrip(path).sample([0.0, 0.4, 2.9])[2].tolist() == path.sample([0.0, 0.4, 2.9])[2].tolist()


def _sum_map(q):
    return np.array([q[0] + q[1]])


@pytest.mark.parametrize(
    "options",
    [{}, {"nearest": ts.Nearest(back=0.05)}, {"slew": 2.0}, {"error": ts.TaskError(_sum_map, 0.1, dim=1)}],
    ids=["plain", "nearest", "slew", "python-map"],
)
def test_a_tracker_pickled_mid_motion_resumes_identically(options):
    tracking, _ = motion(**options)
    drive(tracking, 0, 300)
    clone = pickle.loads(pickle.dumps(tracking))
    assert drive(clone, 300, 400) == drive(tracking, 300, 400)


def test_a_time_scaler_pickled_mid_motion_resumes_identically():
    scaler = ts.TimeScaler(5.0, 0.05, POLICY, rate_slew=1.0, mode="remaining")
    errors = np.abs(np.sin(np.arange(4000) * 0.01)) * 12
    t = np.arange(4000) * 1e-3
    scaler.run(t[:1500], errors[:1500])
    clone = pickle.loads(pickle.dumps(scaler))
    a, b = scaler.run(t[1500:], errors[1500:]), clone.run(t[1500:], errors[1500:])
    assert all(a[k].tolist() == b[k].tolist() for k in a)


def _finish(tracking):
    t = tracking.s
    while not tracking.finished:
        t += 1e-3
        tracking.update(t, tracking.update(t, np.zeros(2))[0] - 0.002)
    return tracking.travel_time


def test_multiprocessing_sends_trackers_to_workers():
    trackers = [motion()[0] for _ in range(2)]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        travel = pool.map(_finish, trackers)
    assert travel == [_finish(t) for t in trackers]


def test_the_readme_loop_reads_the_real_rate_of_the_trackers_own_time_scaler():
    tracking, scaler = motion()
    q, t = np.zeros(2), 0.0
    rates = set()
    while not tracking.finished:
        q_ref, _, _ = tracking.update(t, q)
        snapshot = tracking.time_scaler
        rates.add(snapshot.rate)
        assert (snapshot.s, snapshot.rate, snapshot.travel_time) == (tracking.s, tracking.rate, tracking.travel_time)
        q, t = q_ref - 0.02, t + 1e-3
    assert tracking.time_scaler.finished and len(rates) > 2  # it slowed down, and the snapshot says so
    assert scaler.s == 0.0 and not scaler.finished  # the scaler given is only where it started


def test_a_time_scaler_starts_any_number_of_trackers_and_a_snapshot_changes_none():
    old, scaler = motion()
    path = ts.Quintic([0.0, 0.0], [1.0, 0.5], 2.0)
    new = ts.TrackingScaler(path, scaler, ts.JointError(0.1))
    new.update(0.0, [0.0, 0.0])
    old.update(0.0, [0.0, 0.0])  # both run: each owns its copy
    snapshot = new.time_scaler
    snapshot.update(1.0, 50.0)
    assert snapshot.s > 0.0 and new.s == 0.0


def test_a_tracker_refers_to_its_path_instead_of_copying_it():
    n = 200_000  # ~19 MB of polynomial pieces
    s = np.linspace(0.0, 100.0, n)
    q = np.stack([np.sin(s), np.cos(s)], axis=1)
    path = ts.Sampled(s, q, np.zeros_like(q), np.zeros_like(q))
    before = sys.getrefcount(path)
    rss = Path("/proc/self/statm")
    resident = lambda: int(rss.read_text().split()[1]) * 4096  # noqa: E731
    start = resident()
    trackers = [ts.TrackingScaler(path, ts.TimeScaler(100.0, 0.05, POLICY), ts.JointError(1.0)) for _ in range(5)]
    assert sys.getrefcount(path) > before  # held by reference
    assert resident() - start < 10e6  # five copies would take ~95 MB


def test_two_threads_on_one_tracker_get_a_clear_error():
    class SlowPath:
        duration, dof = 10.0, 1

        def eval(self, s):
            time.sleep(0.3)  # releases the GIL mid-update
            return [s], [1.0], [0.0]

    tracking = ts.TrackingScaler(SlowPath(), ts.TimeScaler(10.0, 0.05, POLICY), ts.JointError(1.0))
    worker = threading.Thread(target=tracking.update, args=(0.0, [0.0]))
    worker.start()
    time.sleep(0.1)
    with pytest.raises(RuntimeError, match="one thread at a time"):
        tracking.update(0.001, [0.0])
    worker.join()
    tracking.update(0.002, [0.0])  # one at a time is fine


def test_immutable_classes_are_shared_between_threads():
    path = ts.Spline(np.linspace(0, 1, 50), np.random.default_rng(1).normal(size=(50, 3)))
    expected = path.sample(np.linspace(0, 1, 1000))[0]
    results = []

    def work():
        results.append(path.sample(np.linspace(0, 1, 1000))[0])

    threads = [threading.Thread(target=work) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert all(r.tolist() == expected.tolist() for r in results)


CLASSES = [ts.Quintic, ts.Spline, ts.Sampled, ts.SemiConstant, ts.Hyperbolic, ts.TimeScaler, ts.JointError,
           ts.TaskError, ts.Nearest, ts.TrackingScaler, ts.robots.PositioningTool]


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_help_documents_the_constructor_with_units_and_sharing(cls):
    doc = cls.__doc__
    signature = cls.__text_signature__
    for name in signature.strip("()").replace("*", "").split(","):
        name = name.split("=")[0].strip()
        if name and name not in ("$cls", "cls"):
            assert name in doc, f"{cls.__name__}: `{name}` undocumented"
    assert "[" in doc, f"{cls.__name__}: no units"
    if cls not in (ts.Quintic, ts.Spline, ts.Sampled):  # their base NativePath says it
        assert "thread" in doc, f"{cls.__name__}: thread sharing undocumented"
    assert "thread" in ts.NativePath.__doc__


def test_version_comes_from_the_package_metadata():
    assert ts.__version__ == importlib.metadata.version("trajscale")


def test_python_m_trajscale_runs_the_command():
    run = subprocess.run([sys.executable, "-m", "trajscale", "--version"], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == importlib.metadata.version("trajscale")
