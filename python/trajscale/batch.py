"""Many simulations in parallel (in Rust, across cores) in chunks, with a progress bar and a
callback after each chunk so that finished results are never lost."""

from __future__ import annotations

import os
from typing import Any, Callable, Mapping, Sequence

from tqdm import tqdm

from trajscale.simulation import simulate_many


def run_batch(
    settings: Sequence[Mapping[str, Any]],
    *,
    threads: int = 0,
    chunk: int = 0,
    progress: bool = True,
    desc: str = "simulations",
    on_chunk: Callable[[int, list[dict[str, Any]]], None] | None = None,
) -> list[dict[str, Any]]:
    """Summaries of every run, in order. ``chunk`` runs go to Rust per call (default: 64 per
    thread); ``on_chunk(first_index, summaries)`` is called after each."""
    threads = threads or os.cpu_count() or 1
    chunk = chunk or 64 * threads
    results: list[dict[str, Any]] = []
    with tqdm(total=len(settings), desc=desc, unit="run", disable=not progress, leave=False) as bar:
        for start in range(0, len(settings), chunk):
            part = simulate_many(list(settings[start : start + chunk]), threads=threads)
            if on_chunk is not None:
                on_chunk(start, part)
            results.extend(part)
            bar.update(len(part))
    return results
