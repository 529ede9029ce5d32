"""Where chunks of work run: on local threads (the default) or as tasks on a Ray cluster. Either way
the results come back in the order of the chunks, and failed or lost chunks are run again."""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass
from typing import Any, Callable, Sequence, TypeVar

T = TypeVar("T")
R = TypeVar("R")

#: Default simulations per chunk and thread on the local backend (as many per Rust call).
LOCAL_CHUNK_PER_THREAD = 64
#: Default simulations per Ray task: the work cut into one chunk per CPU of the cluster, but no
#: fewer than RAY_MIN_CHUNK (Ray's cost per task stays a few per cent of the task) and no more
#: than RAY_MAX_CHUNK (lost work stays small). Measured in benchmarks/tune_speed.py.
RAY_MIN_CHUNK = 32
RAY_MAX_CHUNK = 256


@dataclass(frozen=True)
class Backend:
    """Where :func:`map_chunks` runs its chunks.

    ``kind`` is ``"local"`` (one chunk after another, each spread over ``threads`` threads in
    Rust; 0: all cores) or ``"ray"`` (each chunk a Ray task on one CPU; ``address`` None starts a
    local Ray runtime with ``threads`` CPUs, else it joins that cluster, e.g. ``"auto"`` or
    ``"ray://host:10001"``). ``chunk`` is the number of items per chunk (0: the backend's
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

    def chunk_size(self, items: int) -> int:
        """Items per chunk when ``items`` are to be run (on Ray: one chunk per CPU of the
        cluster, within [RAY_MIN_CHUNK, RAY_MAX_CHUNK])."""
        if self.chunk:
            return self.chunk
        if self.kind == "local":
            return LOCAL_CHUNK_PER_THREAD * self.local_threads()
        cpus = max(1, int(start_ray(self).cluster_resources().get("CPU", 1)))
        return min(RAY_MAX_CHUNK, max(RAY_MIN_CHUNK, -(-items // cpus)))

    def local_threads(self) -> int:
        """Threads of a local chunk."""
        return self.threads or os.cpu_count() or 1


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The backend's command-line options (``--threads`` is the command's own)."""
    parser.add_argument("--ray", nargs="?", const="local", metavar="ADDRESS", help="run chunks as Ray tasks: on a local Ray runtime, or on the cluster at ADDRESS (e.g. auto)")
    parser.add_argument("--chunk", type=int, default=0, metavar="N", help=f"simulations per chunk [default: {LOCAL_CHUNK_PER_THREAD} per thread; with --ray one chunk per CPU, {RAY_MIN_CHUNK} to {RAY_MAX_CHUNK}]")
    parser.add_argument("--retries", type=int, default=3, metavar="N", help="runs again a chunk that failed or whose worker was lost, up to N times [default: 3]")


def from_args(args: argparse.Namespace) -> Backend:
    """The backend that :func:`add_arguments`' options name."""
    if args.ray is None:
        return Backend("local", threads=args.threads, chunk=args.chunk, retries=args.retries)
    address = None if args.ray == "local" else args.ray
    return Backend("ray", address=address, threads=args.threads, chunk=args.chunk, retries=args.retries)


def chunks(items: Sequence[T], size: int) -> list[Sequence[T]]:
    """``items`` cut into consecutive pieces of ``size`` (the last may be shorter)."""
    return [items[i : i + size] for i in range(0, len(items), size)]


def map_chunks(
    fn: Callable[[Any, int], R],
    parts: Sequence[Any],
    backend: Backend = Backend(),
    *,
    on_result: Callable[[int, R], None] | None = None,
) -> list[R]:
    """``[fn(part, threads) for part in parts]`` on ``backend``, in the order of ``parts``.

    ``threads`` is what one call may use (all of a local run's threads, one CPU of a Ray task).
    ``on_result(index, result)`` is called for each part in order, as soon as it and every part
    before it are done, so that a caller saving results writes the same file on either backend.
    A ``ValueError`` (bad input: it would fail again) is raised at once; any other failure of a
    part is retried ``backend.retries`` times, then raised. On Ray, ``fn`` must be importable
    (a module-level function) and picklable with its arguments.
    """
    run = _map_ray if backend.kind == "ray" else _map_local
    return run(fn, parts, backend, on_result or (lambda i, r: None))


def _map_local(fn: Callable[[Any, int], R], parts: Sequence[Any], backend: Backend, on_result: Callable[[int, R], None]) -> list[R]:
    results = []
    for index, part in enumerate(parts):
        for attempt in range(backend.retries + 1):
            try:
                result = fn(part, backend.local_threads())
                break
            except ValueError:
                raise
            except Exception:
                if attempt == backend.retries:
                    raise
        on_result(index, result)
        results.append(result)
    return results


def _map_ray(fn: Callable[[Any, int], R], parts: Sequence[Any], backend: Backend, on_result: Callable[[int, R], None]) -> list[R]:
    ray = start_ray(backend)
    # Ray itself runs a task again when its worker process or node is lost (max_retries);
    # exceptions raised by ``fn`` are retried here, so that a ValueError is not.
    task = ray.remote(num_cpus=1, max_retries=backend.retries)(_call)
    submit = lambda i: task.remote(fn, parts[i], 1)  # noqa: E731
    pending = {submit(i): i for i in range(len(parts))}
    failures = [0] * len(parts)
    done: dict[int, R] = {}
    next_index = 0
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        index = pending.pop(ready[0])
        try:
            done[index] = ray.get(ready[0])
        except ray.exceptions.RayTaskError as err:
            if isinstance(err.cause, ValueError) or failures[index] == backend.retries:
                raise err.cause from None
            failures[index] += 1
            pending[submit(index)] = index
            continue
        while next_index in done:
            on_result(next_index, done[next_index])
            next_index += 1
    return [done[i] for i in range(len(parts))]


def _call(fn: Callable[[Any, int], R], part: Any, threads: int) -> R:
    return fn(part, threads)


def start_ray(backend: Backend) -> Any:
    """The ``ray`` module, connected: to the runtime already started in this process if any,
    else to ``backend.address``, else to a new local runtime with ``backend.threads`` CPUs
    (0: all cores), without dashboard or usage reporting (no network needed)."""
    try:
        import ray
    except ImportError:
        raise ValueError("--ray needs the `ray` package: pip install 'trajscale[ray]'") from None
    if not ray.is_initialized():
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        if backend.address is None:
            ray.init(num_cpus=backend.local_threads(), include_dashboard=False, log_to_driver=False, configure_logging=False)
        else:
            ray.init(address=backend.address, log_to_driver=False, configure_logging=False)
    return ray
