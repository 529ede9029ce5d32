"""Where chunks of simulations run: on local threads (the default) or as tasks on a Ray cluster.
Either way the results come back in the order of the chunks, and failed or lost chunks are run
again, so a sweep or a tune gives the same rows on both."""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping, TypeVar

from trajscale import scenario as scenarios
from trajscale.batch import chunks, threads_for
from trajscale.extras import require

R = TypeVar("R")

#: Default simulations per chunk and thread on the local backend (as many per Rust call).
LOCAL_CHUNK_PER_THREAD = 64
#: Default simulations per Ray task: the work cut into one chunk per CPU of the cluster, but no
#: fewer than RAY_MIN_CHUNK (Ray's cost per task stays a few per cent of the task) and no more
#: than RAY_MAX_CHUNK (lost work stays small). Measured in benchmarks/tune_speed.py.
RAY_MIN_CHUNK = 64
RAY_MAX_CHUNK = 256


@dataclass(frozen=True)
class Backend:
    """Where :func:`map_chunks` runs its chunks.

    ``kind`` is ``"local"`` (one chunk after another, each spread over ``threads`` threads in
    Rust; 0: every core) or ``"ray"`` (each chunk a Ray task on one CPU; ``address`` None starts a
    local Ray runtime with ``threads`` CPUs, else it joins that cluster, e.g. ``"auto"`` or
    ``"ray://host:10001"``). ``chunk`` is the number of simulations per chunk (0: the backend's
    default, see :meth:`chunk_size`); ``retries`` how often a chunk that failed or whose worker
    was lost is run again.
    """

    kind: str = "local"
    address: str | None = None
    threads: int = 0
    chunk: int = 0
    retries: int = 3

    def __post_init__(self) -> None:
        if self.kind not in ("local", "ray"):
            raise ValueError(f"backend `kind` must be local or ray, not {self.kind!r}")
        for name in ("threads", "chunk", "retries"):
            if getattr(self, name) < 0:
                raise ValueError(f"backend `{name}` must be >= 0")

    def chunk_size(self, items: int | None = None) -> int:
        """Simulations per chunk when ``items`` are to be run (None: not known in advance). On
        Ray: one chunk per CPU of the cluster, within [RAY_MIN_CHUNK, RAY_MAX_CHUNK]."""
        if self.chunk:
            return self.chunk
        if self.kind == "local":
            return LOCAL_CHUNK_PER_THREAD * threads_for(self.threads)
        if items is None:
            return RAY_MAX_CHUNK
        return min(RAY_MAX_CHUNK, max(RAY_MIN_CHUNK, -(-items // cluster_cpus(self))))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The backend's command-line options (``--threads`` is the command's own)."""
    parser.add_argument("--ray", nargs="?", const="local", metavar="ADDRESS", help="run chunks as Ray tasks: on a local Ray runtime, or on the cluster at ADDRESS (e.g. auto)")
    parser.add_argument("--chunk", type=int, default=0, metavar="N", help=f"simulations per chunk [default: {LOCAL_CHUNK_PER_THREAD} per thread; with --ray one chunk per CPU, {RAY_MIN_CHUNK} to {RAY_MAX_CHUNK}]")
    parser.add_argument("--retries", type=int, default=3, metavar="N", help="runs again a chunk that failed or whose worker was lost, up to N times [default: 3]")


def from_args(args: argparse.Namespace) -> Backend:
    """The backend that :func:`add_arguments`' options (and ``--threads``) name."""
    if args.ray is None:
        return Backend("local", threads=args.threads, chunk=args.chunk, retries=args.retries)
    require("ray", "ray", "--ray")  # before any work is done
    return Backend("ray", address=None if args.ray == "local" else args.ray, threads=args.threads, chunk=args.chunk, retries=args.retries)


def map_chunks(fn: Callable[[Any, int], R], parts: Iterable[Any], backend: Backend = Backend()) -> Iterator[R]:
    """Yields ``fn(part, threads)`` for each of ``parts`` (taken lazily), in their order, on
    ``backend``.

    ``threads`` is what one call may use (the local threads, one CPU of a Ray task). A
    ``ValueError`` (bad input: it would fail again) is raised at once; any other failure of a part
    is retried ``backend.retries`` times, then raised. On Ray a few parts per CPU are in flight at
    a time, ``fn`` must be importable (a module-level function), and it and the parts picklable.
    """
    if backend.kind == "ray":
        return _map_ray(fn, parts, backend)
    return (_retried(fn, part, threads_for(backend.threads), backend.retries) for part in parts)


def _retried(fn: Callable[[Any, int], R], part: Any, threads: int, retries: int) -> R:
    for attempt in range(retries + 1):
        try:
            return fn(part, threads)
        except ValueError:
            raise
        except Exception:
            if attempt == retries:
                raise
    raise AssertionError("unreachable")


def _map_ray(fn: Callable[[Any, int], R], parts: Iterable[Any], backend: Backend) -> Iterator[R]:
    ray = start_ray(backend)
    # Ray itself runs a task again when its worker process or node is lost (max_retries);
    # exceptions raised by ``fn`` are retried here, so that a ValueError is not.
    task = ray.remote(num_cpus=1, max_retries=backend.retries)(_call)
    window = 2 * cluster_cpus(backend) + 2
    source = enumerate(parts)
    pending: dict[Any, tuple[int, Any, int]] = {}  # ref -> (index, part, failures)
    done: dict[int, R] = {}
    next_index, exhausted = 0, False
    while True:
        while not exhausted and len(pending) + len(done) < window:
            item = next(source, None)
            if item is None:
                exhausted = True
            else:
                pending[task.remote(fn, item[1], 1)] = (item[0], item[1], 0)
        if not pending:
            break
        (ready,), _ = ray.wait(list(pending), num_returns=1)
        index, part, failures = pending.pop(ready)
        try:
            done[index] = ray.get(ready)
        except ray.exceptions.RayTaskError as err:
            if isinstance(err.cause, ValueError) or failures == backend.retries:
                raise err.cause from None
            pending[task.remote(fn, part, 1)] = (index, part, failures + 1)
        while next_index in done:
            yield done.pop(next_index)
            next_index += 1


def _call(fn: Callable[[Any, int], R], part: Any, threads: int) -> R:
    return fn(part, threads)


def start_ray(backend: Backend) -> Any:
    """The ``ray`` module, connected: to the runtime already started in this process if any,
    else to ``backend.address``, else to a new local runtime with ``backend.threads`` CPUs
    (0: every core), without dashboard or usage reporting (no network needed)."""
    ray = require("ray", "ray", "--ray")
    if not ray.is_initialized():
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        if backend.address is None:
            ray.init(num_cpus=threads_for(backend.threads), include_dashboard=False, log_to_driver=False, configure_logging=False)
        else:
            check_reachable(backend.address)
            ray.init(address=backend.address, log_to_driver=False, configure_logging=False)
    return ray


#: Seconds to wait for a Ray address to accept a connection.
CONNECT_TIMEOUT = 3.0


def check_reachable(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """A ``ValueError`` (one line) unless ``address`` (``host:port`` or ``ray://host:port``)
    accepts a TCP connection within ``timeout`` [s]: Ray itself retries an address that does not
    answer for minutes. Other addresses (``auto``) are left to Ray."""
    import socket

    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not port.isdigit() or not host:
        return
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout):
            pass
    except (OSError, OverflowError) as err:
        reason = "no answer" if isinstance(err, TimeoutError) else (getattr(err, "strerror", None) or str(err)).lower()
        raise ValueError(f"--ray {address}: no Ray cluster answers there ({reason} within {timeout:g} s)") from None


def cluster_cpus(backend: Backend) -> int:
    """CPUs of the Ray cluster."""
    return max(1, int(start_ray(backend).cluster_resources().get("CPU", 1)))


def evaluate_chunks(
    scenario: scenarios.Scenario,
    run: str,
    settings_rows: Iterable[Mapping[str, Any]] = ({},),
    unknowns: Iterable[Mapping[str, Any]] = ({},),
    *,
    backend: Backend = Backend(),
    count: int | None = None,
    durations: Iterable[float] | None = None,
) -> Iterator[list[dict[str, Any]]]:
    """The figures of merit of every (settings row, unknowns row) pair of ``run``, settings
    major, one chunk at a time and in order, on ``backend`` (the one chunk runner of ``compare``,
    ``sweep`` and ``tune``). ``count`` (the number of pairs, if known) sizes Ray's chunks. With
    ``durations`` (one travel time [s] per pair), each pair runs as its equal-time baseline: the
    plan retimed uniformly to that time, no feedback. On Ray the workers read the scenario from
    its text, so it must have been loaded from a file."""
    unknowns = [dict(u) for u in unknowns]
    pairs = ({**dict(s), **u} for s in settings_rows for u in unknowns)
    jobs = zip(pairs, durations) if durations is not None else ((p, None) for p in pairs)
    parts = chunks(jobs, backend.chunk_size(count))
    if backend.kind == "local":
        offline = None if durations is not None else scenarios.offline_path(scenario, run)
        return map_chunks(lambda part, threads: _evaluate(scenario, run, part, offline, threads), parts, backend)
    source = Path(scenario.source)
    if not source.is_file():
        raise ValueError(f"--ray: scenario {scenario.name!r} was not loaded from a file; save it and load that")
    job = (source.read_text(encoding="utf-8"), str(source), str(source.parent), run)
    return map_chunks(evaluate_part, ((job, part) for part in parts), backend)


def _evaluate(scenario: scenarios.Scenario, run: str, part: list[tuple[dict[str, Any], float | None]], offline: Any, threads: int) -> list[dict[str, Any]]:
    rows = [row for row, _ in part]
    durations = [d for _, d in part]
    if durations and durations[0] is not None:
        return scenario.evaluate(run, rows, None, threads, durations)
    return scenario.evaluate(run, rows, offline, threads)


def evaluate_part(part: tuple[tuple[str, str, str, str], list[tuple[dict[str, Any], float | None]]], threads: int) -> list[dict[str, Any]]:
    """A Ray task's body: one chunk of (row, duration to stretch to or None) of a run of the
    scenario given as (text, source, folder, run), simulated in Rust on ``threads`` threads."""
    (text, source, folder, run), rows = part
    scenario = _parsed(text, source, folder)
    stretched = bool(rows) and rows[0][1] is not None
    return _evaluate(scenario, run, rows, None if stretched else scenarios.offline_path(scenario, run), threads)


@lru_cache(maxsize=8)
def _parsed(text: str, source: str, folder: str) -> scenarios.Scenario:
    """A worker parses each scenario once."""
    return scenarios.Scenario.parse(text, source, folder)
