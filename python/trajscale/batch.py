"""Many simulations in parallel (in Rust) in chunks, on local threads or Ray tasks
(:mod:`trajscale.backends`), with a progress bar and a callback after each chunk so that
finished results are never lost."""

from __future__ import annotations

from typing import Any, Callable, Mapping, Sequence

from tqdm import tqdm

from trajscale.backends import Backend, chunks, map_chunks
from trajscale.simulation import simulate_many


def run_batch(
    settings: Sequence[Mapping[str, Any]],
    *,
    threads: int = 0,
    chunk: int = 0,
    progress: bool = True,
    desc: str = "simulations",
    on_chunk: Callable[[int, list[dict[str, Any]]], None] | None = None,
    backend: Backend | None = None,
) -> list[dict[str, Any]]:
    """Summaries of every run, in order. ``backend`` (default: local, ``threads`` threads,
    ``chunk`` runs per Rust call) says where chunks run; ``on_chunk(first_index, summaries)`` is
    called after each, in order."""
    backend = backend or Backend(threads=threads, chunk=chunk)
    size = backend.chunk_size(len(settings))
    with tqdm(total=len(settings), desc=desc, unit="run", disable=not progress, leave=False) as bar:

        def done(index: int, part: list[dict[str, Any]]) -> None:
            if on_chunk is not None:
                on_chunk(index * size, part)
            bar.update(len(part))

        parts = map_chunks(simulate_chunk, chunks([dict(s) for s in settings], size), backend, on_result=done)
    return [summary for part in parts for summary in part]


def simulate_chunk(settings: list[dict[str, Any]], threads: int) -> list[dict[str, Any]]:
    """One chunk's summaries, simulated in Rust on ``threads`` threads (a Ray task's body)."""
    return simulate_many(settings, threads=threads)
