"""ROS 2 without ROS: trajectory_msgs/JointTrajectory from ``ros2 topic echo`` YAML, and the
joint_trajectory_controller's sampling arithmetic (to replay what it commands for a given factor).

A trajectory MoveIt planned can be captured with, e.g.::

    ros2 topic echo --once --full-length /display_planned_path > plan.yaml
    ros2 topic echo --once --full-length /joint_trajectory_controller/joint_trajectory > traj.yaml

and turned into a path every scaler accepts: ``trajscale.ros.joint_trajectory_path("traj.yaml")``.
See docs/ros2.md for the wiring into a ros2_control setup.
"""

from __future__ import annotations

import io
import math
import os
import reprlib
from dataclasses import dataclass
from typing import IO, Any, Union

import numpy as np
import yaml

from trajscale import files, strict_yaml
from trajscale._core import ConfigError, NativePath, NonFiniteError, Sampled, ShapeError, Spline

Source = Union[str, "os.PathLike[str]", IO[str]]

#: Largest YAML text read [bytes].
MAX_BYTES = 256 << 20

_short = reprlib.Repr()
_short.maxstring = 40
_short.maxother = 40
_short.maxlist = 8
_short.maxdict = 8


@dataclass(frozen=True)
class JointTrajectory:
    """A trajectory_msgs/JointTrajectory: ``n`` points of ``dof`` joints, arrays row-major per point.

    ``time_from_start`` [s] is strictly increasing; ``velocities`` [unit/s] and ``accelerations``
    [unit/s²] are None when the message leaves them empty (it must do so for every point or none).
    """

    joint_names: tuple[str, ...]
    time_from_start: np.ndarray  # (n,) [s]
    positions: np.ndarray  # (n, dof) [rad or m]
    velocities: np.ndarray | None  # (n, dof) [unit/s]
    accelerations: np.ndarray | None  # (n, dof) [unit/s²]

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    @property
    def duration(self) -> float:
        """Time from the first point to the last [s]."""
        return float(self.time_from_start[-1] - self.time_from_start[0])

    def path(self, boundary: str = "clamped") -> NativePath:
        """The path through the points, its ``s`` starting at 0 at the first point.

        With velocities and accelerations: a quintic between points matching all three at both ends,
        which is the joint_trajectory_controller's own interpolation. With velocities only: a quintic
        through every position and velocity whose accelerations at the points are the mean of the
        two adjacent cubic segments' (the controller interpolates cubics, whose accelerations jump at
        the points). With positions only: the C² cubic spline through them with end conditions
        ``boundary`` ("clamped": rest to rest, or "natural"); the controller would interpolate
        linearly, with velocity jumps at the points.
        """
        s = self.time_from_start - self.time_from_start[0]
        if self.velocities is None:
            return Spline(s, self.positions, boundary=boundary)
        accelerations = self.accelerations
        if accelerations is None:
            accelerations = _knot_accelerations(s, self.positions, self.velocities)
        return Sampled(s, self.positions, self.velocities, accelerations)

    def reordered(self, joint_order: list[str] | tuple[str, ...]) -> JointTrajectory:
        """The same trajectory with its columns in ``joint_order`` (a permutation of ``joint_names``),
        as the controller sorts a message into its own joint order."""
        missing = [name for name in joint_order if name not in self.joint_names]
        extra = [name for name in self.joint_names if name not in joint_order]
        if missing or extra or len(joint_order) != len(set(joint_order)):
            raise _fail(
                ConfigError,
                "joint_order",
                f"must be a permutation of joint_names {list(self.joint_names)}, got {list(joint_order)}",
            )
        columns = [self.joint_names.index(name) for name in joint_order]

        def pick(a: np.ndarray | None) -> np.ndarray | None:
            return None if a is None else a[:, columns]

        return JointTrajectory(
            tuple(joint_order),
            self.time_from_start,
            self.positions[:, columns],
            pick(self.velocities),
            pick(self.accelerations),
        )


def read_joint_trajectory(source: Source, *, index: int | None = None) -> JointTrajectory:
    """Parses a trajectory_msgs/JointTrajectory as ``ros2 topic echo`` prints it (YAML).

    ``source`` is a file name or path, an open text file, or the YAML text itself (a string with a
    newline, or one line of ``--flow-style`` output starting with ``{``). The file may hold several
    messages separated by ``---``; ``index`` chooses one (negative from the end), and is needed when
    there are several. A message that holds the trajectory is unwrapped: moveit_msgs/RobotTrajectory
    (``joint_trajectory``), moveit_msgs/DisplayTrajectory (``trajectory``, a list of one) and a
    control_msgs/FollowJointTrajectory goal (``trajectory``). Invalid content raises ConfigError,
    ShapeError or NonFiniteError whose ``field`` names the point and the field, e.g.
    ``points[3].time_from_start``.
    """
    name, text = _read(source)
    try:
        documents = [d for d in strict_yaml.load_all(text) if d is not None and not _is_message_info(d)]
    except yaml.YAMLError as err:
        raise _fail(ConfigError, "yaml", f"{name}: not YAML: {' '.join(str(err).split())}") from None
    if not documents:
        raise _fail(ConfigError, "yaml", f"{name}: holds no message")
    if index is None:
        if len(documents) > 1:
            raise _fail(ConfigError, "index", f"{name}: holds {len(documents)} messages; choose one with `index`")
        index = 0
    if not -len(documents) <= index < len(documents):
        raise _fail(ConfigError, "index", f"{name}: holds {len(documents)} messages, no message {index}")
    where = name if len(documents) == 1 else f"{name}, message {index % len(documents)}"
    return _parse(where, _unwrap(where, documents[index]))


def joint_trajectory_path(
    source: Source,
    *,
    index: int | None = None,
    joint_order: list[str] | tuple[str, ...] | None = None,
    boundary: str = "clamped",
) -> NativePath:
    """The path of a JointTrajectory in ``ros2 topic echo`` YAML (see ``read_joint_trajectory`` and
    ``JointTrajectory.path``), its columns in ``joint_order`` when given."""
    trajectory = read_joint_trajectory(source, index=index)
    if joint_order is not None:
        trajectory = trajectory.reordered(joint_order)
    return trajectory.path(boundary=boundary)


def jtc_sample(trajectory: JointTrajectory, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The joint_trajectory_controller's sample of ``trajectory`` at trajectory time ``t`` [s] after the
    first point: its polynomial between the two points around ``t`` (linear for positions only, cubic
    with velocities, quintic with velocities and accelerations), the last point held after the end.
    Returns positions, velocities [unit/s] and accelerations [unit/s²], all of the trajectory's own
    time (the controller does not multiply them by its scaling factor)."""
    times = trajectory.time_from_start - trajectory.time_from_start[0]
    if t >= times[-1]:
        zeros = np.zeros(trajectory.dof)
        return trajectory.positions[-1].copy(), zeros, zeros.copy()
    i = max(int(np.searchsorted(times, t, side="right")) - 1, 0)
    h, x = times[i + 1] - times[i], max(t - times[i], 0.0)
    p0, p1 = trajectory.positions[i], trajectory.positions[i + 1]
    if trajectory.velocities is None:
        slope = (p1 - p0) / h
        return p0 + slope * x, slope, np.zeros(trajectory.dof)
    v0, v1 = trajectory.velocities[i], trajectory.velocities[i + 1]
    if trajectory.accelerations is None:
        c = [p0, v0, (-3 * p0 + 3 * p1 - 2 * v0 * h - v1 * h) / h**2, (2 * p0 - 2 * p1 + v0 * h + v1 * h) / h**3]
    else:
        a0, a1 = trajectory.accelerations[i], trajectory.accelerations[i + 1]
        c = [
            p0,
            v0,
            0.5 * a0,
            (-20 * p0 + 20 * p1 - 3 * a0 * h**2 + a1 * h**2 - 12 * v0 * h - 8 * v1 * h) / (2 * h**3),
            (30 * p0 - 30 * p1 + 3 * a0 * h**2 - 2 * a1 * h**2 + 16 * v0 * h + 14 * v1 * h) / (2 * h**4),
            (-12 * p0 + 12 * p1 - a0 * h**2 + a1 * h**2 - 6 * v0 * h - 6 * v1 * h) / (2 * h**5),
        ]
    q = sum(ck * x**k for k, ck in enumerate(c))
    dq = sum(k * ck * x ** (k - 1) for k, ck in enumerate(c) if k >= 1)
    ddq = sum(k * (k - 1) * ck * x ** (k - 2) for k, ck in enumerate(c) if k >= 2)
    return q, dq, ddq


def jtc_replay(trajectory: JointTrajectory, factor: np.ndarray, period: float) -> dict[str, np.ndarray]:
    """Replays the joint_trajectory_controller's update() for ``len(factor)`` cycles of ``period`` [s]
    with speed-scaling factor ``factor[k]`` [1] in cycle k: the first cycle starts the trajectory
    (``traj_time = 0``), each later one advances ``traj_time += period · factor[k]``, and the command
    written to the position interface is the sample one period ahead, at ``traj_time + period``.

    Returns per cycle ``t`` [s], ``traj_time`` [s], the commanded ``q`` and the sampled (unscaled)
    ``dq``, ``ddq`` (each (cycles, dof)).
    """
    factor = np.asarray(factor, dtype=float)
    if factor.ndim != 1 or np.any(factor < 0) or not np.all(np.isfinite(factor)):
        raise _fail(ConfigError, "factor", "must be a 1-D array of finite numbers >= 0 (the controller ignores others)")
    if not (math.isfinite(period) and period > 0):
        raise _fail(ConfigError, "period", f"must be finite and > 0, got {period}")
    traj_time = np.concatenate([[0.0], np.cumsum(period * factor[1:])])
    samples = [jtc_sample(trajectory, tt + period) for tt in traj_time]
    q, dq, ddq = (np.array([sample[i] for sample in samples]) for i in range(3))
    return {"t": period * np.arange(len(factor)), "traj_time": traj_time, "q": q, "dq": dq, "ddq": ddq}


def _knot_accelerations(s: np.ndarray, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Per point, the mean of the accelerations of the cubic Hermite segments on either side (one side
    at the ends)."""
    h = np.diff(s)[:, None]
    dp = q[1:] - q[:-1]
    start = (6 * dp - 2 * h * (2 * dq[:-1] + dq[1:])) / h**2  # at the left end of each segment
    end = (-6 * dp + 2 * h * (dq[:-1] + 2 * dq[1:])) / h**2  # at its right end
    ddq = np.empty_like(q)
    ddq[0], ddq[-1] = start[0], end[-1]
    ddq[1:-1] = 0.5 * (end[:-1] + start[1:])
    return ddq


def _read(source: Source) -> tuple[str, str]:
    """The source's name for messages, and its text."""
    if isinstance(source, io.TextIOBase) or hasattr(source, "read"):
        name = str(getattr(source, "name", "<stream>"))
        try:
            text = source.read(MAX_BYTES + 1)  # type: ignore[union-attr]
        except (OSError, UnicodeDecodeError) as err:
            raise _fail(ConfigError, "source", f"{name}: cannot be read: {err}") from None
        if not isinstance(text, str):
            raise _fail(ConfigError, "source", f"{name}: is not a text stream (open it in text mode)")
        if len(text) > MAX_BYTES:
            raise _fail(ConfigError, "source", f"{name}: is larger than {MAX_BYTES >> 20} MiB, the most trajscale reads")
        return name, text
    if isinstance(source, str) and ("\n" in source or source.lstrip().startswith("{")):
        return "<text>", source
    try:
        return os.fspath(source), files.read_text(source, limit=MAX_BYTES, what="YAML file")  # type: ignore[arg-type]
    except files.FileError as err:
        raise _fail(ConfigError, "source", str(err)) from None
    except TypeError:
        raise _fail(ConfigError, "source", f"must be a file name, an open text file or YAML text, got {type(source).__name__}") from None


def _is_message_info(document: Any) -> bool:
    """Whether ``document`` is what ``ros2 topic echo --include-message-info`` prints before a message."""
    return isinstance(document, dict) and "source_timestamp" in document and "received_timestamp" in document


def _unwrap(where: str, message: Any) -> Any:
    """The JointTrajectory inside a RobotTrajectory, DisplayTrajectory or FollowJointTrajectory goal."""
    if not isinstance(message, dict):
        raise _fail(ConfigError, "message", f"{where}: expected a JointTrajectory mapping, got {type(message).__name__}")
    if "points" in message:
        return message
    if "joint_trajectory" in message:
        return _unwrap(where, message["joint_trajectory"])
    inner = message.get("trajectory")
    if isinstance(inner, list):
        if len(inner) != 1:
            raise _fail(ConfigError, "trajectory", f"{where}: holds {len(inner)} trajectories, expected 1")
        return _unwrap(where, inner[0])
    if isinstance(inner, dict):
        return _unwrap(where, inner)
    raise _fail(ConfigError, "points", f"{where}: no `points` (is this a trajectory_msgs/JointTrajectory?)")


def _parse(where: str, message: dict[str, Any]) -> JointTrajectory:
    names = message.get("joint_names")
    if not isinstance(names, list) or not names or not all(isinstance(n, str) and n for n in names):
        raise _fail(ConfigError, "joint_names", f"{where}: `joint_names` must be a non-empty list of names")
    if len(set(names)) != len(names):
        raise _fail(ConfigError, "joint_names", f"{where}: `joint_names` has duplicates: {_short.repr(names)}")
    points = message["points"]
    if isinstance(points, list) and "..." in points:
        field = f"points[{points.index('...')}]"
        raise _fail(
            ShapeError, field, f"{where}: `{field}` is '...': ros2 topic echo cut the message; echo with --full-length"
        )
    if not isinstance(points, list) or len(points) < 2:
        count = len(points) if isinstance(points, list) else 0
        raise _fail(ConfigError, "points", f"{where}: `points` needs at least 2 points, got {count}")
    dof = len(names)
    times = np.empty(len(points))
    rows: dict[str, list[np.ndarray | None]] = {"positions": [], "velocities": [], "accelerations": []}
    for i, point in enumerate(points):
        field = f"points[{i}]"
        if not isinstance(point, dict):
            raise _fail(ConfigError, field, f"{where}: `{field}` must be a mapping")
        times[i] = _duration(where, f"{field}.time_from_start", point.get("time_from_start"))
        if i > 0 and not times[i] > times[i - 1]:
            raise _fail(
                ConfigError,
                f"{field}.time_from_start",
                f"{where}: `{field}.time_from_start` = {times[i]} s is not after points[{i - 1}]'s {times[i - 1]} s",
            )
        for key, values in rows.items():
            values.append(_vector(where, f"{field}.{key}", point.get(key), dof, required=key == "positions"))
    arrays = {key: _all_or_none(where, key, values) for key, values in rows.items()}
    if arrays["accelerations"] is not None and arrays["velocities"] is None:
        raise _fail(ConfigError, "points[0].velocities", f"{where}: accelerations without velocities")
    return JointTrajectory(
        tuple(names), times, arrays["positions"], arrays["velocities"], arrays["accelerations"]  # type: ignore[arg-type]
    )


#: Largest ``sec`` of a Duration (an int32 in builtin_interfaces).
MAX_SECONDS = 2**31 - 1
#: Largest magnitude of an integer read as a float.
MAX_FLOAT = int(np.finfo(float).max)


def _duration(where: str, field: str, value: Any) -> float:
    """A builtin_interfaces/Duration ``{sec, nanosec}`` in seconds (>= 0; sec an int32 as in the
    message)."""
    if not isinstance(value, dict):
        raise _fail(ConfigError, field, f"{where}: `{field}` must be {{sec: ..., nanosec: ...}}")
    sec, nanosec = value.get("sec", 0), value.get("nanosec", 0)
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in (sec, nanosec)):
        raise _fail(ConfigError, field, f"{where}: `{field}` sec and nanosec must be integers, got {_short.repr(value)}")
    if not 0 <= nanosec < 1_000_000_000 or not 0 <= sec <= MAX_SECONDS:
        raise _fail(ConfigError, field, f"{where}: `{field}` needs sec in [0, {MAX_SECONDS}] and nanosec in [0, 1e9), got {_short.repr(value)}")
    return sec + nanosec * 1e-9


def _vector(where: str, field: str, value: Any, dof: int, *, required: bool) -> np.ndarray | None:
    """``dof`` finite numbers, or None for a missing or empty optional field."""
    if value is None or value == []:
        if required:
            raise _fail(ShapeError, field, f"{where}: `{field}` is empty, expected {dof} values (one per joint)")
        return None
    if not isinstance(value, list):
        raise _fail(ConfigError, field, f"{where}: `{field}` must be a list of numbers")
    if len(value) != dof:
        raise _fail(ShapeError, field, f"{where}: `{field}` has length {len(value)}, expected {dof} (joint_names)")
    for j, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise _fail(ConfigError, f"{field}[{j}]", f"{where}: `{field}[{j}]` must be a number, got {_short.repr(v)}")
        if isinstance(v, int) and not -MAX_FLOAT <= v <= MAX_FLOAT:
            raise _fail(NonFiniteError, f"{field}[{j}]", f"{where}: `{field}[{j}]` = {_short.repr(v)} is beyond a float's range")
        if not math.isfinite(v):
            raise _fail(NonFiniteError, f"{field}[{j}]", f"{where}: `{field}[{j}]` is {v}, must be finite")
    return np.array(value, dtype=float)


def _all_or_none(where: str, key: str, values: list[np.ndarray | None]) -> np.ndarray | None:
    """The rows stacked, None if no point has them; an error if only some do."""
    given = [v is not None for v in values]
    if not any(given):
        return None
    if not all(given):
        i = given.index(not given[0])
        state = {True: "given", False: "empty"}
        raise _fail(
            ConfigError,
            f"points[{i}].{key}",
            f"{where}: `points[{i}].{key}` is {state[given[i]]} but `points[0].{key}` is {state[given[0]]}:"
            " give it for every point or for none",
        )
    return np.stack(values)  # type: ignore[arg-type]


def _fail(kind: type[Exception], field: str, message: str) -> Exception:
    error = kind(message)
    error.field = field  # type: ignore[attr-defined]
    return error
