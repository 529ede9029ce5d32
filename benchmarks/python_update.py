"""Per-call cost of the per-tick scaler calls from Python (µs, mean and p99), with timeit.

Calls timed (one control tick each, the clock advancing 1 ms per call, a check every 50 calls):

- ``TimeScaler.update(t, error)``;
- ``TrackingScaler.update(t, q)`` (returns three new arrays) on a clamped cubic ``Spline`` path
  with 2 and with 7 joints, joint-space error;
- ``TrackingScaler.update_into(t, q, q_ref, dq_ref, ddq_ref)`` (caller-owned arrays), 2 and 7;
- for scale, the best peer measured in the same process: Ruckig's steady-state tick for 7 joints,
  ``update(inp, out); out.pass_to_input(inp)`` (without ``pass_to_input`` every call would
  recompute the trajectory), on a 1000 s motion (``ruckig``, the ``bench`` extra).

The path lasts long enough (10⁴ s) that no motion finishes during the measurement, so every call
does the full work. The mean comes from long batches (``timeit`` with ``number = --batch``); the
p50/p99/max from isolated single calls (``number = 1``, ``--samples`` of them: colder caches
than back-to-back calls, as in a real control loop), with the cost of the empty
statement (timeit's loop plus advancing the clock, median, printed as ``overhead``) subtracted
from both. Usage::

    .venv/bin/python benchmarks/python_update.py [--samples 20000] [--batch 20000]

The last lines compare the 7-joint calls with Ruckig's (ratio: ours / Ruckig's mean).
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


RUCKIG = "Ruckig update + pass_to_input (7 joints)"


def ruckig_case():
    """Ruckig's steady-state tick for 7 joints (``clock()`` called too, as its cost is subtracted)."""
    from ruckig import InputParameter, OutputParameter, Result, Ruckig

    otg, inp, out = Ruckig(7, DT), InputParameter(7), OutputParameter(7)
    inp.current_position, inp.target_position = [0.0] * 7, [1e3] * 7  # ~1000 s: never finishes here
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1.0] * 7, [1.0] * 7, [1.0] * 7
    assert otg.update(inp, out) == Result.Working
    out.pass_to_input(inp)
    return RUCKIG, "clock(); u(inp, out); p(inp)", {"u": otg.update, "p": out.pass_to_input, "inp": inp, "out": out}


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
    yield ruckig_case()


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
    ap.add_argument("--samples", type=int, default=20000, help="single calls timed per round (p50/p99)")
    ap.add_argument("--batch", type=int, default=20000, help="calls per batch for the mean")
    ap.add_argument("--rounds", type=int, default=3, help="rounds over every case (noise: min/median over rounds)")
    args = ap.parse_args()

    raw_means, p50, p99, worst = {}, {}, {}, {}
    empty_means, empty_singles = [], []
    for _ in range(args.rounds):  # interleaved, so a burst of load does not hit one case only
        singles, mean = measure("clock()", {}, args.samples, args.batch)
        empty_means.append(mean)
        empty_singles.append(float(np.median(singles)))
        for name, stmt, env in cases():
            singles, mean = measure(stmt, env, args.samples, args.batch)
            net = (singles - empty_singles[-1]) * 1e6
            raw_means.setdefault(name, []).append(mean)
            p50.setdefault(name, []).append(np.percentile(net, 50))
            p99.setdefault(name, []).append(np.percentile(net, 99))
            worst.setdefault(name, []).append(net.max())
    overhead = min(empty_means)
    print(f"per-call cost from Python [µs]: mean of back-to-back calls (batches of {args.batch}, best of {args.rounds} rounds);"
          f" p50, p99 of {args.samples} isolated single calls (median of {args.rounds} rounds; colder caches, as in a 1 kHz"
          " loop); max over all single calls (includes preemption)")
    print(f"timeit scaffolding (loop + clock) subtracted: {overhead * 1e6:.3f} µs per back-to-back call,"
          f" {np.median(empty_singles) * 1e6:.3f} µs per single call; 'raw' keeps it")
    print(f"    {'call':<38} {'raw':>7} {'mean':>7} {'p50':>7} {'p99':>7} {'max':>9}")
    for name in raw_means:
        raw = min(raw_means[name])
        print(f"    {name:<38} {raw * 1e6:>7.3f} {(raw - overhead) * 1e6:>7.3f} {np.median(p50[name]):>7.3f}"
              f" {np.median(p99[name]):>7.3f} {max(worst[name]):>9.1f}")
    peer = min(raw_means[RUCKIG]) - overhead
    print(f"7 joints beside Ruckig ({peer * 1e6:.3f} µs per steady-state tick, same process), mean per call:")
    for name in ("TrackingScaler.update (7 joints)", "TrackingScaler.update_into (7 joints)"):
        ours = min(raw_means[name]) - overhead
        print(f"    {name:<38} {ours * 1e6:>7.3f} µs  = {ours / peer:.2f} × Ruckig's")


if __name__ == "__main__":
    main()
