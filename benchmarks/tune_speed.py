"""Tune and Ray throughput on paper_sim2's scaled run: trials per second of ``tune`` (nominal: one
simulation per trial; robust: compare's 27 unknowns per trial) on local threads and on a local
Ray runtime, and what Ray adds per chunk (the same simulations cut into chunks of 1 to 512)."""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from trajscale import scenario, tune
from trajscale.backends import Backend, chunks, map_chunks, start_ray
from trajscale.batch import simulate_chunk

SPACE = ["e1=0.1:2", "e2=2:20", "t_check=0.01:0.5:log", "slowdown=0.5:0.95", "speedup=1.01:1.5"]


def trials_per_second(backend: Backend, trials: int, robust: bool, batch: int) -> float:
    """Trials per second of the search loop (Optuna + simulations; no output files)."""
    base = scenario.builtin("paper_sim2").runs["scaled"]
    points = tune.Unknowns.of_compare().points(base) if robust else [{}]
    problem = tune.Problem(base, tune.parse_space(SPACE), constraints=[tune.parse_constraint("max_error_2nd_half<=5")], points=points)
    with tempfile.TemporaryDirectory() as tmp:
        study = tune.open_study(problem, Path(tmp) / "study.journal", seed=0)
        start = time.perf_counter()
        tune.run_trials(study, problem, trials, backend, batch=batch, progress=False)
        return trials / (time.perf_counter() - start)


def chunk_overhead(sims: int, sizes: list[int], repeats: int) -> dict:
    """Seconds for ``sims`` simulations locally (2 threads, one call) and on Ray per chunk size;
    Ray's cost per chunk is (Ray's time - local time) · CPUs / chunks."""
    base = scenario.builtin("paper_sim2").runs["scaled"]
    settings = [{**base, "e1": 0.1 + 0.9 * i / sims} for i in range(sims)]
    best = lambda f: min(_timed(f) for _ in range(repeats))  # noqa: E731
    local = best(lambda: map_chunks(simulate_chunk, [settings], Backend(threads=2)))
    rows = []
    for size in sizes:
        parts = chunks(settings, size)
        seconds = best(lambda: map_chunks(simulate_chunk, parts, Backend("ray")))
        rows.append({"chunk": size, "chunks": len(parts), "seconds": seconds, "vs_local": seconds / local, "overhead_per_chunk_ms": 1e3 * (seconds - local) * 2 / len(parts)})
    return {"sims": sims, "local_seconds": local, "per_sim_ms_per_core": 1e3 * local * 2 / sims, "ray": rows}


def empty_chunk_ms(tasks: int, repeats: int) -> float:
    """Ray's round trip of a chunk with no work [ms of one CPU]: ``tasks`` empty chunks over 2 CPUs."""
    seconds = min(_timed(lambda: map_chunks(_length, [[]] * tasks, Backend("ray"))) for _ in range(repeats))
    return 1e3 * seconds * 2 / tasks


def _length(part, threads) -> int:
    return len(part)


def _timed(f) -> float:
    start = time.perf_counter()
    f()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trials", type=int, default=60, help="trials per measurement")
    parser.add_argument("--batch", type=int, default=8, help="trials asked and simulated together")
    parser.add_argument("--sims", type=int, default=1024, help="simulations of the chunk measurement")
    parser.add_argument("--repeats", type=int, default=3, help="best of this many")
    args = parser.parse_args()
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    start = time.perf_counter()
    start_ray(Backend("ray", threads=2))
    ray_init = time.perf_counter() - start
    print(f"Ray local runtime (2 CPUs) started in {ray_init:.1f} s; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    map_chunks(simulate_chunk, [[scenario.builtin("paper_sim2").runs["scaled"]]] * 4, Backend("ray"))  # workers up
    tune_rows = []
    for robust in (False, True):
        for name, backend in (("local threads", Backend(threads=2)), ("ray local", Backend("ray"))):
            rate = trials_per_second(backend, args.trials, robust, args.batch)
            tune_rows.append({"mode": "robust (27 sims/trial)" if robust else "nominal (1 sim/trial)", "backend": name, "trials_per_s": rate})
            print(f"tune {tune_rows[-1]['mode']:24} {name:14} {rate:7.1f} trials/s")
    empty = empty_chunk_ms(1000, args.repeats)
    print(f"ray: an empty chunk costs {empty:.2f} ms of a CPU (1000 tasks on 2 CPUs)")
    overhead = chunk_overhead(args.sims, [1, 4, 16, 64, 256, 512], args.repeats)
    print(f"{args.sims} simulations: local threads (2) {overhead['local_seconds']:.3f} s ({overhead['per_sim_ms_per_core']:.2f} ms per simulation and core)")
    for r in overhead["ray"]:
        print(f"  ray, chunk {r['chunk']:4d} ({r['chunks']:4d} tasks): {r['seconds']:.3f} s = {r['vs_local']:.2f}× local, {r['overhead_per_chunk_ms']:.2f} ms per chunk")
    out = Path(__file__).with_name("results")
    out.mkdir(exist_ok=True)
    (out / "tune_speed.json").write_text(json.dumps({"ray_init_s": ray_init, "tune": tune_rows, "empty_chunk_ms": empty, "chunks": overhead}, indent=2))


if __name__ == "__main__":
    main()
