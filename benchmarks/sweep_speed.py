"""Sweep throughput: 10,000 simulations of paper_sim2's scaled run over a parameter grid, on 1
and 2 threads in the same run (simulations per second, per core, and the 1 → 2 core scaling)."""

import argparse
import json
import os
import time
from pathlib import Path

import itertools

from trajscale import scenario, sweep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=10_000, help="simulations at 2 threads (1 thread gets a fifth)")
    args = parser.parse_args()
    loaded = scenario.builtin("paper_sim2")
    grid = {"t_check": [0.02 + 0.02 * i for i in range(10)], "e1": [0.1 * (i + 1) for i in range(10)], "e2": [2.0 * (i + 1) for i in range(10)], "slowdown": [0.5 + 0.05 * i for i in range(10)]}
    settings = list(itertools.islice(sweep.combinations(grid), args.runs))
    results = {}
    for threads, count in ((1, len(settings) // 5), (2, len(settings))):
        start = time.perf_counter()
        summaries = scenario.evaluate(loaded, "scaled", settings[:count], threads=threads)
        elapsed = time.perf_counter() - start
        simulated = sum(s["travel_time"] + 1.0 for s in summaries)
        results[threads] = {"runs": count, "seconds": elapsed, "runs_per_s": count / elapsed, "runs_per_s_per_core": count / elapsed / threads, "x_real_time": simulated / elapsed}
        print(f"{threads} thread(s): {count} runs in {elapsed:.2f} s = {count / elapsed:.0f} runs/s ({count / elapsed / threads:.0f} per core), {simulated / elapsed:.0f}× real time")
    scaling = results[2]["runs_per_s"] / results[1]["runs_per_s"]
    print(f"scaling 1 → 2 threads: {scaling:.2f}× (cores: {os.cpu_count()})")
    out = Path(__file__).with_name("results")
    out.mkdir(exist_ok=True)
    (out / "sweep_speed.json").write_text(json.dumps({"threads": results, "scaling": scaling}, indent=2))


if __name__ == "__main__":
    main()
