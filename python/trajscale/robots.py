"""Robots: the paper's 2-DOF positioning tool and its circle task, and URDF robots (shipped or
your own) as ``Multibody`` models, with Cartesian tool paths turned into joint paths."""

from __future__ import annotations

import sys
import warnings
import xml.etree.ElementTree as ET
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
    "URDFWarning",
    "arm_com_map",
    "available",
    "circle",
    "circle_poses",
    "describe",
    "describe_file",
    "ignored_elements",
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


class URDFWarning(UserWarning):
    """Something in a URDF the model accepted as given (``Multibody.warnings``) or ignores."""


def load(
    name_or_urdf_path: str | PathLike[str],
    *,
    base: str | None = None,
    tip: str | None = None,
    locked: dict[str, float] | None = None,
    tool_frame: str | None = None,
) -> Multibody:
    """A shipped robot by name (see ``available()``) or a URDF file by path.

    The chain from link ``base`` (default: the root) to link ``tip`` (default: every joint below
    ``base``) moves; ``locked`` joints (``{joint: position}``, [rad] or [m]) and every joint off
    the chain are rigid at the given position (default 0), their links' mass kept, as Pinocchio's
    ``buildReducedModel``. Mimic joints follow their leader. The tool frame is ``tool_frame``, else
    the shipped robot's, else ``tip``, else the last link depth first (the tip of a serial chain).
    A bad URDF or option raises a ``ConfigError`` naming the joint, link or option; what the model
    accepted as given (an inertia negative within rounding) is shown as a ``URDFWarning``."""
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
    if tool_frame is None and tip is None:
        tool_frame = tool
    model = Multibody.from_urdf(
        xml, urdf_path=str(path.resolve()), tool_frame=tool_frame, base=base, tip=tip, locked=locked
    )
    for message in model.warnings:
        warnings.warn(f"{path}: {message}", URDFWarning, stacklevel=2)
    return model


# What a dynamics model does not read, by where it sits in the URDF, and why that is fine.
_IGNORED = {
    ("robot", "transmission"): "actuators and gear ratios are not modelled",
    ("robot", "gazebo"): "simulator settings",
    ("link", "visual"): "geometry, not dynamics",
    ("link", "collision"): "geometry, not dynamics",
    ("joint", "safety_controller"): "soft limits are not enforced",
    ("joint", "calibration"): "calibration is not modelled",
    ("joint", "dynamics"): 'used only by [plant] friction = "urdf"',
}


def ignored_elements(xml: str) -> list[str]:
    """One line per kind of URDF element the model does not read (with how many there are and
    why), in a fixed order; elements trajscale does not know at all are listed too."""
    root = ET.fromstring(xml)
    counts: dict[tuple[str, str], int] = {}
    for child in root:
        if child.tag in ("link", "joint"):
            for element in child:
                if (child.tag, element.tag) in _IGNORED:
                    counts[child.tag, element.tag] = counts.get((child.tag, element.tag), 0) + 1
        elif child.tag != "material" and isinstance(child.tag, str):
            counts["robot", child.tag] = counts.get(("robot", child.tag), 0) + 1
    lines = []
    for (parent, tag), count in sorted(counts.items()):
        why = _IGNORED.get((parent, tag), "not a URDF element trajscale reads")
        where = "" if parent == "robot" else f" in <{parent}>"
        lines.append(f"ignored: {count} <{tag}>{where} ({why})")
    return lines


def describe(model: Multibody, xml: str) -> str:
    """What was read from a URDF: each coordinate's joint (kind, limits, ``<dynamics>``), the
    joints that are no coordinate (mimic or rigid), the tool frame, one line per warning and per
    kind of ignored element."""
    lower, upper = model.position_limits
    damping, friction = model.joint_dynamics
    lines = [
        f"{model.name}: {model.dof} joints, tool frame {model.tool_frame}",
        f"  {'#':>2}  {'joint':28} {'type':9} {'lower':>8} {'upper':>8} {'velocity':>8} {'effort':>8}"
        f" {'damping':>8} {'friction':>8}",
    ]
    columns = zip(
        model.joint_names, model.joint_kinds, lower, upper, model.velocity_limits, model.torque_limits, damping, friction
    )
    for k, (name, kind, lo, hi, vel, eff, d, f) in enumerate(columns):
        lines.append(f"  {k:>2}  {name:28} {kind:9} {lo:8.4g} {hi:8.4g} {vel:8.4g} {eff:8.4g} {d:8.4g} {f:8.4g}")
    for joint in ET.fromstring(xml).findall("joint"):
        name, kind = joint.get("name"), joint.get("type")
        if kind == "fixed" or name in model.joint_names:
            continue
        mimic = joint.find("mimic")
        role = f"mimics {mimic.get('joint')}" if mimic is not None else "rigid (locked or off the chain)"
        lines.append(f"      {name:28} {kind:9} {role}")
    lines += [f"warning: {w}" for w in model.warnings]
    lines += ignored_elements(xml)
    return "\n".join(lines)


def describe_file(path: str | PathLike[str]) -> str:
    """``describe`` of the URDF file at ``path`` (its warnings printed there, not warned); a
    ``ConfigError`` names the file (and, for a scenario given instead, the command it takes)."""
    path = Path(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", URDFWarning)
            model = load(path)
    except ConfigError as err:
        raise _file_error(path, err) from None
    return describe(model, files.read_text(path, what="URDF file"))


def _file_error(path: Path, err: ConfigError) -> ConfigError:
    """``err`` of the URDF ``path`` as one line naming the file and what was expected."""
    field = getattr(err, "field", "")
    reason = str(err).removeprefix(f"invalid `{field}`: ")
    if field == "robot":  # no such file or robot: the message names it
        return err
    if path.suffix.lower() == ".toml":
        message = f"{path}: expected a URDF file, got a TOML file ({reason}); a scenario runs with `trajscale run {path}`"
    elif field == "urdf":
        message = f"{path}: expected a URDF file (robot XML): {reason}"
    else:
        message = f"{path}: {err}"
    error = ConfigError(message)
    error.field = field
    return error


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
    """Each shipped robot: ``name``, ``dof``, ``tool_frame``, nominal ``torque_limits`` [N·m or N]
    and which joints are ``revolute``."""
    from trajscale import _core

    return _core.robots()


def format_table(rows: list[dict]) -> str:
    """The robots as an aligned text table."""
    lines = [f"{'robot':18} {'dof':>3}  {'tool frame':16} {'joints':10} torque limits [N·m or N]"]
    for r in rows:
        joints = "".join("R" if revolute else "P" for revolute in r["revolute"])
        limits = ", ".join(f"{v:g}" for v in r["torque_limits"])
        lines.append(f"{r['name']:18} {r['dof']:>3}  {r['tool_frame']:16} {joints:10} {limits}")
    return "\n".join(lines)


def add_parser(sub) -> None:
    """Registers ``trajscale robots``: the shipped robots, or what is read from a URDF file."""
    parser = sub.add_parser("robots", help="list the shipped robots, or show what is read from a URDF file")
    parser.add_argument("urdf", nargs="?", help="a URDF file: print its joints, limits, tool frame and warnings")
    parser.set_defaults(func=_command)


def _command(args) -> int:
    if args.urdf is not None:
        print(describe_file(args.urdf))
        return 0
    print(format_table(shipped()))
    print("\nR: revolute, P: prismatic. Use one in a scenario as [robot] name = \"...\".")
    return 0
