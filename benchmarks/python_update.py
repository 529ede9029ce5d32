"""Per-call cost of the per-tick scaler calls from Python (µs, mean and p99), with timeit.

Calls timed (one control tick each, the clock advancing 1 ms per call, a check every 50 calls):

- ``TimeScaler.update(t, error)``;
- ``TrackingScaler.update(t, q)`` (returns three new arrays) on a clamped cubic ``Spline`` path
  with 2 and with 7 joints, joint-space error;
- ``TrackingScaler.update_into(t, q, q_ref, dq_ref, ddq_ref)`` (caller-owned arrays), 2 and 7.

The path lasts long enough (10⁴ s) that no motion finishes during the measurement, so every call
does the full work. The mean comes from long batches (``timeit`` with ``number = --batch``); the
p99 from single calls (``number = 1``, ``--samples`` of them), with the cost of the empty
statement (timeit's loop plus advancing the clock, median, printed as ``overhead``) subtracted
from both. Usage::

    .venv/bin/python benchmarks/python_update.py [--samples 20000] [--batch 20000]
"""

from __future__ import annotations

import argparse
import itertools
import timeit

import numpy as np

import trajscale as ts

DURATION = 1e4  # [s] never reached: every call does a full update
DT = 1e-3
T_CHECK = 0.05
POLICY = ts.SemiConstant(0.5, 10.0, 1.05, 0.77)


def spline(dof: int) -> ts.Spline:
    rng = np.random.default_rng(dof)
    times = np.linspace(0.0, DURATION, 11)
    return ts.Spline(times, rng.uniform(-1.0, 1.0, size=(len(times), dof)))


def scaler() -> ts.TimeScaler:
    return ts.TimeScaler(DURATION, T_CHECK, POLICY, initial_check=True)


def cases():
    """(name, statement, globals) per benchmark; ``clock()`` yields the next tick's time."""
    yield "TimeScaler.update", "u(clock(), 3.0)", {"u": scaler().update}
    for dof in (2, 7):
        tracking = ts.TrackingScaler(spline(dof), scaler(), ts.JointError(1.0))
        q = np.full(dof, 0.01)
        yield f"TrackingScaler.update ({dof} joints)", "u(clock(), q)", {"u": tracking.update, "q": q}
    for dof in (2, 7):
        tracking = ts.TrackingScaler(spline(dof), scaler(), ts.JointError(1.0))
        q, out = np.full(dof, 0.01), [np.zeros(dof) for _ in range(3)]
        yield (f"TrackingScaler.update_into ({dof} joints)", "u(clock(), q, a, b, c)",
               {"u": tracking.update_into, "q": q, "a": out[0], "b": out[1], "c": out[2]})


def measure(stmt: str, env: dict, samples: int, batch: int) -> tuple[np.ndarray, float]:
    """Single-call times [s] and the mean per call of long batches [s] (overhead included)."""
    env = dict(env, clock=itertools.count(0.0, DT).__next__)
    timer = timeit.Timer(stmt, globals=env)
    timer.timeit(1000)  # warm-up
    singles = np.array(timer.repeat(repeat=samples, number=1))
    mean = min(timer.repeat(repeat=5, number=batch)) / batch
    return singles, mean


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20000, help="single calls timed for the p99")
    ap.add_argument("--batch", type=int, default=20000, help="calls per batch for the mean")
    args = ap.parse_args()

    empty_singles, empty_mean = measure("clock()", {}, args.samples, args.batch)
    overhead_single = float(np.median(empty_singles))
    print(f"per-call cost from Python [µs] (overhead subtracted: {empty_mean * 1e6:.3f} µs per batched call,"
          f" {overhead_single * 1e6:.3f} µs per single call)")
    print(f"    {'call':<38} {'mean':>8} {'p50':>8} {'p99':>8} {'max':>8}")
    for name, stmt, env in cases():
        singles, mean = measure(stmt, env, args.samples, args.batch)
        net = (singles - overhead_single) * 1e6
        print(f"    {name:<38} {(mean - empty_mean) * 1e6:>8.3f} {np.percentile(net, 50):>8.3f}"
              f" {np.percentile(net, 99):>8.3f} {net.max():>8.2f}")


if __name__ == "__main__":
    main()
