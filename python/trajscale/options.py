"""The command line's shared vocabulary: options every command spells the same way, the one range
grammar (``lo:hi:n``, ``lo:hi``, ``...:log``) and value lists, and the metrics ``--metric`` offers.

A range is ``lo:hi`` followed by optional tags: ``:n`` (a whole number, n ≥ 1) asks for ``n``
values evenly spaced from ``lo`` to ``hi``, ``:log`` makes the spacing (or the sampling)
logarithmic. ``sweep`` needs a count (it runs every value); ``tune`` samples ``lo:hi``
continuously (integers over a whole-number setting) and ``lo:hi:n`` among the ``n`` values. A
list is ``a,b,c``; ``none`` removes a key.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from trajscale import _core

#: The error objectives ``--metric`` offers in every command (all minimized; units: the run's
#: error unit, ``saturation_time`` in s, ``path_length`` in m): the scenario crate's table.
METRICS: tuple[str, ...] = _core.METRICS
#: The figures of merit of one simulation that objectives and constraints may name.
FIGURES = ("travel_time", *METRICS)
#: The default error objective: the first half of the motion, where a robot that starts off the
#: path has the same large error under every setting, is left out.
DEFAULT_METRIC = METRICS[0]
class OptionError(ValueError):
    """An option's value is invalid; the message names the option and the value."""


@dataclass(frozen=True)
class Range:
    """``lo:hi[:n][:log]``: from ``lo`` to ``hi``, ``count`` values (None: continuous), evenly
    spaced or (``log``) geometrically."""

    low: float
    high: float
    count: int | None = None
    log: bool = False

    def values(self) -> list[float]:
        """The ``count`` values of the range, ends included (one value: ``lo``)."""
        if self.count is None:
            raise OptionError(f"{self}: give how many values, {self.low:g}:{self.high:g}:n")
        if self.count == 1:
            return [self.low]
        space = np.geomspace if self.log else np.linspace
        return [float(v) for v in space(self.low, self.high, self.count)]

    def __str__(self) -> str:
        return ":".join([f"{self.low:g}", f"{self.high:g}", *([str(self.count)] if self.count else []), *(["log"] if self.log else [])])


def parse_range(text: str) -> Range:
    """Reads ``lo:hi``, ``lo:hi:n``, ``lo:hi:log`` or ``lo:hi:n:log``; a ``ValueError`` says what
    is wrong."""
    parts = [p.strip() for p in text.split(":")]
    log = parts[-1] == "log"
    if log:
        parts = parts[:-1]
    if len(parts) not in (2, 3):
        raise OptionError(f"range {text!r} must be lo:hi, lo:hi:n, lo:hi:log or lo:hi:n:log")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise OptionError(f"range {text!r}: lo and hi must be numbers") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise OptionError(f"range {text!r}: lo and hi must be finite")
    count = None
    if len(parts) == 3:
        if not parts[2].isdigit() or int(parts[2]) < 1:
            raise OptionError(f"range {text!r}: n must be a whole number of at least 1, got {parts[2]!r}")
        count = int(parts[2])
    if count != 1 and not low < high:
        raise OptionError(f"range {text!r}: lo must be below hi")
    if log and low <= 0:
        raise OptionError(f"range {text!r}: a log range needs lo > 0")
    return Range(low, high, count, log)


def is_range(text: str) -> bool:
    """Whether ``text`` is written as a range (it has a ``:``)."""
    return ":" in text


def one_line(message: str) -> str:
    """``message`` with its control characters (a newline in a spec the user gave) escaped: an
    error is one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in message)


def scalar(text: str) -> Any:
    """One value of a list: ``none`` (None), ``true``/``false``, a number, else the text."""
    if text.lower() == "none":
        return None
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    try:
        return float(text)
    except ValueError:
        return text


def numbers(text: str) -> list[float]:
    """argparse type of a list of finite numbers ``a,b,c`` (or a range ``lo:hi:n``)."""
    try:
        values = parse_range(text).values() if is_range(text) else [float(v) for v in text.split(",")]
    except ValueError as err:
        message = str(err) if isinstance(err, OptionError) else f"{text!r}: expected numbers separated by commas, e.g. 0,0.5,1"
        raise argparse.ArgumentTypeError(message) from None
    if not values or not all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"{text!r}: expected finite numbers")
    return values


def add_out(parser: argparse.ArgumentParser, default: str | None, *, resumed: str | None = None) -> None:
    """``--out`` (required without a default) and ``--force``; ``resumed`` names the file of
    ``--out`` that a rerun resumes (the folder is then written in place, not replaced)."""
    where = f" [default: {default}]" if default else ""
    what = f"output folder; its {resumed} is resumed" if resumed else f"output folder, replaced whole at the end{where}"
    parser.add_argument("--out", default=default, required=default is None, help=what)
    verb = "write into" if resumed else "replace"
    parser.add_argument("--force", action="store_true", help=f"{verb} --out even if it is not an earlier trajscale output")


def add_threads(parser: argparse.ArgumentParser) -> None:
    """``--threads`` and ``--no-progress``."""
    from trajscale.batch import threads_argument

    parser.add_argument("--threads", type=threads_argument, default=0, help="worker threads, or CPUs of a local Ray runtime (0: every core; more are capped)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_metric(parser: argparse.ArgumentParser, what: str) -> None:
    """``--metric``: one of :data:`METRICS`, the same choices in every command."""
    parser.add_argument("--metric", default=DEFAULT_METRIC, choices=METRICS, help=f"{what} [default: {DEFAULT_METRIC}]")


def add_fail_fast(parser: argparse.ArgumentParser, what: str = "run") -> None:
    """``--fail-fast``: stop at the first failed run instead of recording it and going on."""
    parser.add_argument("--fail-fast", action="store_true", help=f"stop at the first {what} that fails (by default a failed {what} is recorded with its error, the rest still run, and the exit status is 1)")


def add_unknowns(parser: argparse.ArgumentParser, role: str) -> None:
    """``--payload``, ``--friction``, ``--limit-scale``: the grid of unknowns (default: the
    scenario's ``[unknowns]`` table)."""
    from trajscale.unknowns import LABELS

    flags = {"payload": ("--payload", "KG,..."), "friction": ("--friction", "B,..."), "limit_scale": ("--limit-scale", "K,...")}
    for key, label in LABELS.items():
        flag, metavar = flags[key]
        parser.add_argument(flag, dest=key, type=numbers, default=None, metavar=metavar, help=f"{label} of {role} [default: the scenario's [unknowns] {key}]")


def add_backend(parser: argparse.ArgumentParser) -> None:
    """``--ray``, ``--chunk``, ``--retries`` (where chunks of simulations run)."""
    from trajscale import backends

    backends.add_arguments(parser)


def failures_line(failed: int, total: int, what: str = "runs") -> str:
    """The last line of a command with failures: how many of how many."""
    return f"{failed} of {total} {what} failed"
