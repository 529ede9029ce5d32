"""Robots: the paper's 2-DOF positioning tool and its circle task, and URDF robots (shipped or
your own) as ``Multibody`` models, with Cartesian tool paths turned into joint paths."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from trajscale import files
from trajscale._core import (
    ConfigError,
    Multibody,
    PositioningTool,
    arm_com_map,
    circle_pose_samples,
    circle_samples,
    paper_com_reference,
    paper_joint_path,
    paper_task_info,
    polyline_pose_samples,
    polyline_samples,
)

__all__ = [
    "Multibody",
    "PositioningTool",
    "PaperTask",
    "arm_com_map",
    "available",
    "circle",
    "circle_poses",
    "load",
    "paper_task",
    "polyline",
    "polyline_poses",
]

# The shipped URDFs and the one table of their tool frames (robots.toml; README.md beside it).
DATA = Path(__file__).with_name("data") / "robots"


@dataclass(frozen=True)
class PaperTask:
    """The paper's task: the arm's CoM once around a circle, its angle a 2 s quintic."""

    centre: tuple[float, float]
    radius: float  # R [m], also the error's scale
    duration: float  # T_orig [s]
    start_q: tuple[float, float]  # the robot's initial joints (off the path) [m, rad]

    def joint_path(self, samples: int = 401):
        """The joint path as a ``trajscale.Sampled`` path."""
        return paper_joint_path(samples)

    def com_reference(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """CoM reference ``(p, dp, ddp)`` [m, m/s, m/s²] at original time ``s`` [s]."""
        return tuple(np.array(v) for v in paper_com_reference(s))


def paper_task() -> PaperTask:
    """The spec's task (docs/positioning-tool.md)."""
    cx, cy, radius, duration, q0 = paper_task_info()
    return PaperTask((cx, cy), radius, duration, q0)


def _shipped() -> dict[str, dict[str, str]]:
    return tomllib.loads((DATA / "robots.toml").read_text(encoding="utf-8"))


def available() -> list[str]:
    """Names of the shipped robots (``trajscale.robots.load(name)``)."""
    return sorted(_shipped())


def _error(message: str) -> ConfigError:
    error = ConfigError(f"invalid `robot`: {message}")
    error.field = "robot"
    return error


def load(name_or_urdf_path: str | PathLike[str]) -> Multibody:
    """A shipped robot by name (see ``available()``; its ``tool_frame`` set) or a URDF file by
    path (no tool frame: pass ``frame=`` to the frame methods). A bad URDF raises a
    ``ConfigError`` naming the joint or link."""
    shipped = _shipped()
    key = str(name_or_urdf_path)
    if key in shipped:
        path, tool = DATA / shipped[key]["urdf"], shipped[key]["tool_frame"]
    else:
        path, tool = Path(name_or_urdf_path), None
        if not path.is_file():
            raise _error(f"{key!r} is neither a shipped robot ({', '.join(sorted(shipped))}) nor a URDF file")
    try:
        xml = files.read_text(path, what="URDF file")
    except files.FileError as err:
        raise _error(str(err)) from None
    return Multibody.from_urdf(xml, urdf_path=str(path.resolve()), tool_frame=tool)


def circle(center, radius: float, normal, duration: float, samples: int = 401) -> tuple[np.ndarray, np.ndarray]:
    """One revolution of a circle [m] about ``normal``, rest to rest over ``duration`` [s]
    (minimum-jerk angle): ``(times (n,), points (n, 3))`` for ``Multibody.cartesian_path``."""
    return circle_samples(tuple(center), radius, tuple(normal), duration, samples)


def polyline(vertices, duration: float, samples_per_segment: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """Straight segments through ``vertices`` ``(m, 3)`` [m], at rest at each vertex, each
    taking a share of ``duration`` [s] proportional to its length: ``(times, points)``."""
    return polyline_samples(np.asarray(vertices, dtype=float), duration, samples_per_segment)


def circle_poses(
    center, radius: float, normal, duration: float, start, samples: int = 401
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The :func:`circle` with the tool turning with it: quaternion ``start`` ``[x, y, z, w]``
    at the start, turned about ``normal`` by the circle's angle on the same timing law:
    ``(times, points, quaternions (n, 4))`` for ``Multibody.cartesian_path(..., orientations=)``."""
    return circle_pose_samples(tuple(center), radius, tuple(normal), duration, samples, tuple(start))


def polyline_poses(
    vertices, orientations, duration: float, samples_per_segment: int = 100
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The :func:`polyline` with a quaternion ``[x, y, z, w]`` per vertex ``(m, 4)``, slerped on
    the position's timing law: ``(times, points, quaternions (n, 4))``."""
    vertices, orientations = np.asarray(vertices, dtype=float), np.asarray(orientations, dtype=float)
    return polyline_pose_samples(vertices, orientations, duration, samples_per_segment)


# ---- ``trajscale robots``: the command that lists the shipped robots ----------------------------


def shipped() -> list[dict]:
    """Each shipped robot: ``name``, ``dof``, ``tool_frame``, nominal torque ``limits`` [N·m or N]
    and which joints are ``revolute``."""
    from trajscale import _core

    return _core.robots()


def format_table(rows: list[dict]) -> str:
    """The robots as an aligned text table."""
    lines = [f"{'robot':18} {'dof':>3}  {'tool frame':16} {'joints':10} torque limits [N·m or N]"]
    for r in rows:
        joints = "".join("R" if revolute else "P" for revolute in r["revolute"])
        limits = ", ".join(f"{v:g}" for v in r["limits"])
        lines.append(f"{r['name']:18} {r['dof']:>3}  {r['tool_frame']:16} {joints:10} {limits}")
    return "\n".join(lines)


def add_parser(sub) -> None:
    """Registers ``trajscale robots``."""
    parser = sub.add_parser("robots", help="list the shipped robots (joints, tool frame, torque limits)")
    parser.set_defaults(func=_command)


def _command(args) -> int:
    print(format_table(shipped()))
    print("\nR: revolute, P: prismatic. Use one in a scenario as [robot] name = \"...\".")
    return 0
