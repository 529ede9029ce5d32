"""Speed of the closed-loop simulation: the Rust engine from Python against a plain-Python baseline.

Measures, in one run on this machine:

(a) the Rust engine from Python, ``Scenario.simulate`` (trajscale-scenario), for each run of paper_sim2
    (``none``, ``scaled``, ``nearest``): best of ``--repeat`` wall times, as × real time
    (simulated seconds per wall second; simulated seconds = ticks × 1 ms);
(b) the plain-Python baseline (``benchmarks/plain_python_sim.py``: numpy model, scipy
    ``solve_ivp`` per control period, ``trajscale.TimeScaler``) for the scaled run, one run
    (``--baseline-duration`` shortens its horizon; the rate is then that of the shorter run);
(c) ``Scenario.evaluate`` throughput on 1 and 2 threads: runs per second, and
    per second per thread (≈ per core when there are at least that many cores).

Prints a table and writes ``benchmarks/results/simulation_speed.json``. Usage::

    .venv/bin/python benchmarks/simulation_speed.py [--repeat 20] [--batch 40] [--baseline-duration S]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import trajscale
from trajscale.scenario import builtin

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import plain_python_sim  # noqa: E402

DT = 1e-3


def best_of(fn, repeat: int) -> tuple[float, object]:
    """Smallest wall time of ``repeat`` calls [s] and the last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def rust_runs(repeat: int) -> dict[str, dict]:
    scenario = builtin("paper_sim2")
    results = {}
    for name in scenario.runs:
        settings = scenario.settings_json(name)
        scenario.simulate(name)  # warm-up (page faults, caches)
        wall, (columns, summary) = best_of(lambda: scenario.simulate(name), repeat)
        simulated = len(columns["t"]) * DT
        results[name] = {
            "settings": settings,
            "ticks": len(columns["t"]),
            "simulated_s": simulated,
            "best_wall_s": wall,
            "x_real_time": simulated / wall,
            "us_per_tick": wall / len(columns["t"]) * 1e6,
            "travel_time": summary["travel_time"],
        }
    return results


def baseline_run(duration: float | None) -> dict:
    t0 = time.perf_counter()
    trace = plain_python_sim.simulate(duration, scaled=True)
    wall = time.perf_counter() - t0
    ticks = len(trace["t"])
    return {
        "horizon": "full run" if duration is None else f"first {duration} s",
        "ticks": ticks,
        "simulated_s": ticks * DT,
        "wall_s": wall,
        "x_real_time": ticks * DT / wall,
        "us_per_tick": wall / ticks * 1e6,
        "rhs_calls": int(trace["rhs_calls"]),
        "summary": plain_python_sim.summary(trace),
    }


def many_runs(batch: int, threads: list[int], simulated_per_run: float) -> dict[str, dict]:
    scenario = builtin("paper_sim2")
    rows = [{} for _ in range(batch)]
    scenario.evaluate("scaled", rows[: max(threads)], None, max(threads))  # warm-up
    out = {}
    for n in threads:
        wall, summaries = best_of(lambda: scenario.evaluate("scaled", rows, None, n), 3)
        assert all("error" not in s for s in summaries), summaries
        out[str(n)] = {
            "threads": n,
            "runs": batch,
            "best_wall_s": wall,
            "runs_per_s": batch / wall,
            "runs_per_s_per_thread": batch / wall / n,
            "x_real_time_total": batch * simulated_per_run / wall,
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20, help="best of N for the Rust runs")
    ap.add_argument("--batch", type=int, default=40, help="runs per Scenario.evaluate call")
    ap.add_argument("--baseline-duration", type=float, default=None, help="shorten the baseline run [s]")
    ap.add_argument("--out", type=Path, default=HERE / "results" / "simulation_speed.json")
    args = ap.parse_args()

    cores = os.cpu_count() or 1
    load = os.getloadavg()[0]
    print(f"simulation speed, paper_sim2 — {platform.processor() or platform.machine()}, {cores} CPUs, Python {platform.python_version()},"
          f" load average {load:.2f} at start")
    if load > 0.5:
        print("    (the machine is busy: wall times include contention from other processes)")

    rust = rust_runs(args.repeat)
    print(f"\n(a) Rust engine via Scenario.simulate (best of {args.repeat}):")
    print(f"    {'run':<8} {'ticks':>6} {'sim [s]':>8} {'wall [ms]':>10} {'µs/tick':>8} {'× real time':>12}")
    for name, r in rust.items():
        print(f"    {name:<8} {r['ticks']:>6} {r['simulated_s']:>8.3f} {r['best_wall_s'] * 1e3:>10.2f} {r['us_per_tick']:>8.3f} {r['x_real_time']:>12.0f}")

    print("\n(b) plain-Python baseline (numpy + scipy solve_ivp RK45 per 1 ms + trajscale.TimeScaler), scaled run, one run:")
    base = baseline_run(args.baseline_duration)
    print(f"    {base['horizon']}: {base['ticks']} ticks, {base['simulated_s']:.3f} s simulated in {base['wall_s']:.2f} s wall"
          f" → {base['x_real_time']:.3f} × real time ({base['us_per_tick']:.0f} µs/tick, {base['rhs_calls']} plant evaluations)")
    ratio = rust["scaled"]["x_real_time"] / base["x_real_time"]
    print(f"    Rust / baseline speed ratio (scaled run): {ratio:,.0f}×")

    threads = [1, 2]
    many = many_runs(args.batch, threads, rust["scaled"]["simulated_s"])
    print(f"\n(c) Scenario.evaluate, {args.batch} scaled runs per call (best of 3):")
    for n, r in many.items():
        print(f"    {n} thread(s): {r['runs_per_s']:.1f} runs/s, {r['runs_per_s_per_thread']:.1f} runs/s per thread,"
              f" {r['x_real_time_total']:.0f} × real time in total")
    if cores < max(threads):
        print(f"    (only {cores} CPU(s): the {max(threads)}-thread figure is not per physical core)")

    results = {
        "machine": {"platform": platform.platform(), "processor": platform.processor(), "cpus": cores,
                    "load_average_at_start": load, "load_average_at_end": os.getloadavg()[0],
                    "python": platform.python_version(), "numpy": np.__version__, "trajscale": trajscale.__version__},
        "rust_simulate": rust,
        "plain_python_baseline": base,
        "rust_over_baseline_scaled": ratio,
        "evaluate_many": many,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2, default=str) + "\n")
    print(f"\nwrote {args.out.relative_to(Path.cwd()) if args.out.is_relative_to(Path.cwd()) else args.out}")


if __name__ == "__main__":
    main()
