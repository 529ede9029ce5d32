"""Helpers of many-run commands: thread counts, lazy chunks of rows, and the progress bar."""

from __future__ import annotations

import argparse
import itertools
import os
from typing import Iterable, Iterator, TypeVar

T = TypeVar("T")


def cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def threads_for(threads: int) -> int:
    """Worker threads for a request: 0 is every core, more than the cores are capped; a negative
    count is an error."""
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise ValueError(f"--threads {threads}: must be 0 (every core) or a positive number")
    return min(threads or cores(), cores())


def threads_argument(text: str) -> int:
    """argparse type of ``--threads``."""
    try:
        return threads_for(int(text))
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err) if "--threads" in str(err) else f"{text!r} is not a whole number") from None


def chunks(items: Iterable[T], size: int) -> Iterator[list[T]]:
    """Consecutive lists of ``size`` items (the last may be shorter), taken lazily."""
    iterator = iter(items)
    while part := list(itertools.islice(iterator, size)):
        yield part
