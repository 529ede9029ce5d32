"""Tune and Ray throughput on paper_sim2's scaled run: trials per second of ``tune`` (nominal: one
simulation per trial; robust: compare's 27 unknowns per trial) on local threads and on a local
Ray runtime, and what Ray adds per chunk (the same simulations cut into chunks of 1 to 512).

Each measurement reports wall time and CPU time: the CPU seconds of this process and every
process it started (Ray's raylet, GCS and workers), from /proc. On a shared machine the wall
time depends on the other load; the CPU time much less, so Ray's cost per chunk is computed
from it: (Ray's CPU time - the local CPU time) / chunks."""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from trajscale import scenario, tune
from trajscale.backends import Backend, evaluate_chunks, map_chunks, start_ray

SPACE = ["e1=0.1:2", "e2=2:20", "t_check=0.01:0.5:log", "slowdown=0.5:0.95", "speedup=1.01:1.5"]
PAPER = scenario.builtin("paper_sim2")


def tree_cpu_seconds() -> float:
    """User + system CPU seconds of this process and all its descendants (Linux /proc)."""
    parents, cpu = {}, {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parents[int(entry)] = int(fields[1])
            cpu[int(entry)] = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    me = os.getpid()

    def mine(pid: int) -> bool:
        while pid > 1:
            if pid == me:
                return True
            pid = parents.get(pid, 0)
        return False

    return sum(c for pid, c in cpu.items() if mine(pid))


def measured(f) -> tuple[float, float]:
    """(wall seconds, CPU seconds) of ``f()``."""
    cpu, wall = tree_cpu_seconds(), time.perf_counter()
    f()
    return time.perf_counter() - wall, tree_cpu_seconds() - cpu


def tune_speed(backend: Backend, trials: int, robust: bool, batch: int) -> dict:
    """Trials per wall second and CPU seconds per trial of the search loop (Optuna and the
    simulations; no output files)."""
    points = tune.unknowns_grid(PAPER) if robust else [{}]
    problem = tune.Problem(PAPER, "scaled", tune.parse_space(SPACE), constraints=[tune.parse_constraint("max_error_2nd_half<=5")], points=points)
    with tempfile.TemporaryDirectory() as tmp:
        study = tune.open_study(problem, Path(tmp) / "study.journal", seed=0)
        wall, cpu = measured(lambda: tune.run_trials(study, problem, trials, backend, batch=batch, progress=False))
    return {"trials_per_s": trials / wall, "cpu_ms_per_trial": 1e3 * cpu / trials}


def chunk_cost(sims: int, sizes: list[int], repeats: int) -> dict:
    """``sims`` simulations locally (2 threads, one call) and on Ray cut into chunks of each size
    (best of ``repeats``, by CPU time)."""
    settings = [{"e1": 0.1 + 0.9 * i / sims} for i in range(sims)]
    best = lambda f: min((measured(f) for _ in range(repeats)), key=lambda m: m[1])  # noqa: E731
    run = lambda backend: list(evaluate_chunks(PAPER, "scaled", settings, backend=backend))  # noqa: E731
    local_wall, local_cpu = best(lambda: run(Backend(threads=2, chunk=sims)))
    rows = []
    for size in sizes:
        count = -(-sims // size)
        wall, cpu = best(lambda: run(Backend("ray", chunk=size)))
        rows.append({"chunk": size, "chunks": count, "wall_s": wall, "cpu_s": cpu, "cpu_vs_local": cpu / local_cpu, "cpu_ms_per_chunk": 1e3 * (cpu - local_cpu) / count})
    return {"sims": sims, "local_wall_s": local_wall, "local_cpu_s": local_cpu, "cpu_ms_per_sim": 1e3 * local_cpu / sims, "ray": rows}


def _length(part, threads) -> int:
    return len(part)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trials", type=int, default=60, help="trials per tune measurement")
    parser.add_argument("--batch", type=int, default=8, help="trials asked and simulated together")
    parser.add_argument("--sims", type=int, default=1024, help="simulations of the chunk measurement")
    parser.add_argument("--repeats", type=int, default=3, help="best of this many")
    args = parser.parse_args()
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    start = time.perf_counter()
    start_ray(Backend("ray", threads=2))
    ray_init = time.perf_counter() - start
    print(f"Ray local runtime (2 CPUs) started in {ray_init:.1f} s; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    list(evaluate_chunks(PAPER, "scaled", [{}] * 4, backend=Backend("ray", chunk=1)))  # workers up
    wall, cpu = min((measured(lambda: list(map_chunks(_length, [[]] * 1000, Backend("ray")))) for _ in range(args.repeats)), key=lambda m: m[1])
    empty = {"wall_ms": 1e3 * wall / 1000, "cpu_ms": 1e3 * cpu / 1000}
    print(f"ray, an empty chunk: {empty['cpu_ms']:.2f} ms CPU, {empty['wall_ms']:.2f} ms wall (1000 tasks on 2 CPUs)")
    tune_rows = []
    for robust in (False, True):
        for name, backend in (("local threads", Backend(threads=2)), ("ray local", Backend("ray"))):
            row = {"mode": "robust (27 sims/trial)" if robust else "nominal (1 sim/trial)", "backend": name, **tune_speed(backend, args.trials, robust, args.batch)}
            tune_rows.append(row)
            print(f"tune {row['mode']:24} {name:14} {row['trials_per_s']:7.1f} trials/s  {row['cpu_ms_per_trial']:7.1f} ms CPU per trial")
    cost = chunk_cost(args.sims, [1, 4, 16, 64, 256, 512], args.repeats)
    print(f"{args.sims} simulations on local threads (2): {cost['local_wall_s']:.3f} s wall, {cost['local_cpu_s']:.3f} s CPU ({cost['cpu_ms_per_sim']:.2f} ms CPU per simulation)")
    for r in cost["ray"]:
        print(f"  ray, chunk {r['chunk']:4d} ({r['chunks']:4d} tasks): {r['wall_s']:.3f} s wall, {r['cpu_s']:.3f} s CPU = {r['cpu_vs_local']:.2f}× local, {r['cpu_ms_per_chunk']:+.2f} ms CPU per chunk")
    out = Path(__file__).with_name("results")
    out.mkdir(exist_ok=True)
    (out / "tune_speed.json").write_text(json.dumps({"ray_init_s": ray_init, "empty_chunk": empty, "tune": tune_rows, "chunks": cost}, indent=2))


if __name__ == "__main__":
    main()
