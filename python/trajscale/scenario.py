"""Scenario files (TOML): a named set of runs of the paper's task, validated on load.

A scenario has ``name``, ``description``, a ``[defaults]`` table and ``[[runs]]``; each run is
its defaults overridden by its own keys. Every error names the file and the key.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Callable

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from trajscale._core import ConfigError, check_paper_run


class ScenarioError(ConfigError):
    """A scenario file is invalid; the message names the file and the key (``field``)."""


def _number(lo: float = -math.inf, hi: float = math.inf, *, open_lo: bool = False) -> Callable[[Any], str | None]:
    def check(v: Any) -> str | None:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return "expected a number"
        if not math.isfinite(v) and not (hi == math.inf and v == math.inf):
            return "expected a finite number"
        if v < lo or (open_lo and v == lo) or v > hi:
            return f"must be in {'(' if open_lo else '['}{lo}, {hi}]"
        return None

    return check


def _integer(lo: int) -> Callable[[Any], str | None]:
    def check(v: Any) -> str | None:
        if isinstance(v, bool) or not isinstance(v, int):
            return "expected an integer"
        return None if v >= lo else f"must be >= {lo}"

    return check


def _boolean(v: Any) -> str | None:
    return None if isinstance(v, bool) else "expected true or false"


def _choice(*names: str) -> Callable[[Any], str | None]:
    def check(v: Any) -> str | None:
        return None if v in names else f"must be one of {', '.join(names)}"

    return check


def _pair(item: Callable[[Any], str | None]) -> Callable[[Any], str | None]:
    def check(v: Any) -> str | None:
        if not isinstance(v, list) or len(v) != 2:
            return "expected a list of two numbers"
        return next((f"[{i}] {m}" for i, x in enumerate(v) if (m := item(x))), None)

    return check


# Every key a run may have, with its check. The Rust core checks cross-field rules again.
RUN_SCHEMA: dict[str, Callable[[Any], str | None]] = {
    "timing": _choice("none", "error", "nearest", "hollerbach", "torque_limited"),
    "policy": _choice("semi_constant", "hyperbolic"),
    "t_check": _number(0.0, open_lo=True),
    "e1": _number(0.0),
    "e2": _number(0.0, open_lo=True),
    "speedup": _number(1.0),
    "slowdown": _number(0.0, 1.0, open_lo=True),
    "e_ok": _number(0.0, open_lo=True),
    "min_factor": _number(0.0, 1.0, open_lo=True),
    "max_factor": _number(1.0),
    "mode": _choice("total", "remaining", "absolute"),
    "initial_check": _boolean,
    "min_rate": _number(0.0, 1.0, open_lo=True),
    "max_rate": _number(1.0),
    "rate_slew": _number(0.0, open_lo=True),
    "nearest_back": _number(0.0),
    "nearest_ahead": _number(0.0),
    "nearest_samples": _integer(2),
    "payload": _number(0.0),
    "friction": _pair(_number(0.0)),
    "limit_scale": _number(0.0, open_lo=True),
    "omega": _number(0.0, open_lo=True),
    "dt": _number(0.0, 0.1, open_lo=True),
    "substeps": _integer(1),
    "extra_time": _number(0.0, 60.0),
    "path_samples": _integer(2),
    "start_on_path": _boolean,
    "noise_std": _number(0.0),
    "seed": _integer(0),
    "dropout": _pair(_number(0.0)),
    "payload_change_t": _number(0.0),
    "payload_change_mass": _number(0.0),
    "tl_margin": _number(0.0, 0.99),
    "tl_gain": _number(0.0, open_lo=True),
}
TOP_KEYS = {"name", "description", "defaults", "runs"}


@dataclass
class Scenario:
    """A validated scenario: its name, description and the settings of each run by name."""

    name: str
    description: str = ""
    runs: dict[str, dict[str, Any]] = field(default_factory=dict)
    source: str = "<memory>"


def _fail(source: str, key: str, message: str) -> ScenarioError:
    error = ScenarioError(f"{source}: `{key}` {message}")
    error.field = key
    return error


def _check_table(source: str, where: str, table: Any) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise _fail(source, where, "must be a table")
    for key, value in table.items():
        path = f"{where}.{key}" if where else key
        if key == "name" and where.startswith("runs"):
            if not isinstance(value, str) or not value:
                raise _fail(source, path, "expected a non-empty string")
            continue
        if key not in RUN_SCHEMA:
            raise _fail(source, path, "is not a known setting")
        if message := RUN_SCHEMA[key](value):
            raise _fail(source, path, message)
    return dict(table)


def parse(data: dict[str, Any], source: str = "<memory>") -> Scenario:
    """Validates a scenario given as a dict (as read from TOML)."""
    for key in data:
        if key not in TOP_KEYS:
            raise _fail(source, key, "is not a known top-level key (name, description, defaults, runs)")
    for key in ("name", "runs"):
        if key not in data:
            raise _fail(source, key, "is missing")
    if not isinstance(data["name"], str) or not data["name"]:
        raise _fail(source, "name", "expected a non-empty string")
    defaults = _check_table(source, "defaults", data.get("defaults", {}))
    runs = data["runs"]
    if not isinstance(runs, list) or not runs:
        raise _fail(source, "runs", "expected a non-empty array of tables ([[runs]])")
    scenario = Scenario(data["name"], str(data.get("description", "")), source=source)
    for i, run in enumerate(runs):
        settings = {**defaults, **_check_table(source, f"runs[{i}]", run)}
        name = settings.pop("name", None)
        if name is None:
            raise _fail(source, f"runs[{i}].name", "is missing")
        if name in scenario.runs:
            raise _fail(source, f"runs[{i}].name", f"repeats the run name {name!r}")
        settings.setdefault("timing", "none")
        try:  # the rules between fields (e1 < e2, ...), checked by the core itself
            check_paper_run(settings)
        except ConfigError as err:
            raise _fail(source, f"runs[{i}].{err.field}", f"({name!r}): {err}") from None
        scenario.runs[name] = settings
    return scenario


def load(path: str | Path) -> Scenario:
    """Reads and validates a scenario file; a name without a path is a shipped scenario."""
    path = Path(path)
    if not path.exists() and path.suffix == "" and path.parent == Path("."):
        return builtin(path.name)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise _fail(str(path), "file", f"cannot be read: {err.strerror}") from None
    except tomllib.TOMLDecodeError as err:
        raise _fail(str(path), "file", f"is not valid TOML: {err}") from None
    return parse(data, str(path))


def builtin(name: str) -> Scenario:
    """A scenario shipped with the package (``paper_sim1``, ``paper_sim2``)."""
    text = resources.files("trajscale.scenarios").joinpath(f"{name}.toml")
    if not text.is_file():
        raise _fail(name, "name", f"is not a shipped scenario (have: {', '.join(builtin_names())})")
    return parse(tomllib.loads(text.read_text(encoding="utf-8")), f"{name}.toml")


def builtin_names() -> list[str]:
    """Names of the shipped scenarios."""
    files = resources.files("trajscale.scenarios").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))
