"""trajectory_msgs/JointTrajectory from `ros2 topic echo` YAML: the paths against the polynomials the
fixtures were sampled from, the joint_trajectory_controller's interpolation against the path, and
errors that name the point and the field.

The fixtures in data/ are byte for byte what `ros2 topic echo` prints (rosidl_runtime_py's
message_to_yaml, each message followed by `---`) for points sampled from
q1(t) = 0.2 + 0.5 t² − 0.3 t³ + 0.05 t⁵ and q2(t) = −0.4 t + 0.1 t⁴ at t = 0, 0.5, 1.25, 2 s.
"""

import io
from pathlib import Path

import numpy as np
import pytest

import trajscale as ts
from trajscale import ros

DATA = Path(__file__).parent / "data"
ECHO = DATA / "ros2_echo_joint_trajectory.yaml"
TWO = DATA / "ros2_echo_two_trajectories.yaml"


def poly(t):
    """The fixtures' trajectory and its first two derivatives at times ``t`` (shape (len(t), 2))."""
    t = np.asarray(t, dtype=float)
    q = np.stack([0.2 + 0.5 * t**2 - 0.3 * t**3 + 0.05 * t**5, -0.4 * t + 0.1 * t**4], axis=-1)
    dq = np.stack([t - 0.9 * t**2 + 0.25 * t**4, -0.4 + 0.4 * t**3], axis=-1)
    ddq = np.stack([1.0 - 1.8 * t + t**3, 1.2 * t**2], axis=-1)
    return q, dq, ddq


def test_echo_output_parses_to_the_message():
    trajectory = ros.read_joint_trajectory(ECHO)
    assert trajectory.joint_names == ("panda_joint1", "panda_joint2")
    np.testing.assert_array_equal(trajectory.time_from_start, [0.0, 0.5, 1.25, 2.0])
    q, dq, ddq = poly(trajectory.time_from_start)
    np.testing.assert_allclose(trajectory.positions, q, atol=1e-15)
    np.testing.assert_allclose(trajectory.velocities, dq, atol=1e-15)
    np.testing.assert_allclose(trajectory.accelerations, ddq, atol=1e-15)
    assert trajectory.duration == 2.0 and trajectory.dof == 2


def test_with_accelerations_the_path_is_the_quintic_through_them():
    # Each segment of a global quintic is the unique quintic matching q, dq, ddq at its ends.
    path = ros.joint_trajectory_path(ECHO)
    assert isinstance(path, ts.Sampled) and path.duration == 2.0 and path.dof == 2
    s = np.linspace(0.0, 2.0, 37)
    got = path.sample(s)
    for g, expected in zip(got, poly(s)):
        np.testing.assert_allclose(g, expected, atol=1e-12)


def test_with_velocities_only_a_cubic_is_reproduced():
    # Points of a global cubic with velocities only: the cubic segments' accelerations agree at the
    # points, so their mean is exact and the quintic through (q, dq, ddq) is the cubic itself.
    t = np.array([0.0, 0.4, 1.0, 1.7])

    def cubic(t):
        return 0.1 + 0.3 * t - 0.8 * t**2 + 0.5 * t**3, 0.3 - 1.6 * t + 1.5 * t**2, -1.6 + 3.0 * t

    q, dq, _ = cubic(t)
    trajectory = ros.JointTrajectory(("j",), t, q[:, None], dq[:, None], None)
    s = np.linspace(0.0, 1.7, 29)
    got = trajectory.path().sample(s)
    for g, expected in zip(got, cubic(s)):
        np.testing.assert_allclose(g[:, 0], expected, atol=1e-12)


def test_positions_only_give_a_spline_through_them():
    text = ECHO.read_text()
    # Drop velocities and accelerations as a message with only positions prints them: empty lists.
    for key in ("velocities", "accelerations"):
        text = strip_field(text, key)
    trajectory = ros.read_joint_trajectory(text)
    assert trajectory.velocities is None and trajectory.accelerations is None
    path = trajectory.path()
    assert isinstance(path, ts.Spline)
    q, dq, _ = path.sample(np.array([0.0, 0.5, 1.25, 2.0]))
    np.testing.assert_allclose(q, poly([0.0, 0.5, 1.25, 2.0])[0], atol=1e-12)
    np.testing.assert_allclose(dq[[0, -1]], 0.0, atol=1e-12)  # clamped: rest to rest
    _, _, ddq = trajectory.path(boundary="natural").sample(np.array([0.0, 2.0]))
    np.testing.assert_allclose(ddq, 0.0, atol=1e-12)


def strip_field(text, key):
    """The echo text with the block list under ``key`` replaced by ``key: []`` in every point."""
    out, skipping = [], False
    for line in text.splitlines(keepends=True):
        if line.strip() == f"{key}:":
            out.append(line.replace(f"{key}:", f"{key}: []"))
            skipping = True
        elif skipping and line.startswith("  - "):
            continue
        else:
            skipping = False
            out.append(line)
    return "".join(out)


def test_jtc_interpolation_matches_the_path_and_the_polynomial():
    # The controller's quintic (coefficients from its source) and the core's Sampled path are two
    # implementations of the same interpolation; both must give the polynomial.
    trajectory = ros.read_joint_trajectory(ECHO)
    path = trajectory.path()
    for s in np.linspace(0.0, 1.999, 23):
        q, dq, ddq = ros.jtc_sample(trajectory, s)
        pq, pdq, pddq = path.eval(s)
        eq, edq, eddq = (x[0] for x in poly([s]))
        np.testing.assert_allclose(q, eq, atol=1e-12)
        np.testing.assert_allclose(dq, edq, atol=1e-12)
        np.testing.assert_allclose(ddq, eddq, atol=1e-11)
        np.testing.assert_allclose(q, pq, atol=1e-12)
    q, dq, _ = ros.jtc_sample(trajectory, 5.0)  # after the end: the last point, at rest
    np.testing.assert_allclose(q, poly([2.0])[0][0], atol=1e-15)
    assert np.all(dq == 0.0)


def test_jtc_cubic_and_linear_interpolation():
    t = np.array([0.0, 1.0, 3.0])
    q = np.array([[0.0], [1.0], [0.0]])
    linear = ros.JointTrajectory(("j",), t, q, None, None)
    np.testing.assert_allclose(ros.jtc_sample(linear, 2.0)[0], [0.5])
    np.testing.assert_allclose(ros.jtc_sample(linear, 2.0)[1], [-0.5])
    # Cubic Hermite on [0, 1] from (0, v0 = 0) to (1, v1 = 0): 3x² − 2x³.
    cubic = ros.JointTrajectory(("j",), t, q, np.zeros((3, 1)), None)
    np.testing.assert_allclose(ros.jtc_sample(cubic, 0.25)[0], [3 * 0.0625 - 2 * 0.015625])
    np.testing.assert_allclose(ros.jtc_sample(cubic, 0.25)[2], [6 - 12 * 0.25])


def test_multi_document_file_needs_an_index():
    with pytest.raises(ts.ConfigError, match="holds 2 messages; choose one with `index`") as err:
        ros.read_joint_trajectory(TWO)
    assert err.value.field == "index"
    first = ros.read_joint_trajectory(TWO, index=0)
    second = ros.read_joint_trajectory(TWO, index=1)
    np.testing.assert_array_equal(ros.read_joint_trajectory(TWO, index=-1).positions, second.positions)
    np.testing.assert_array_equal(second.time_from_start, [0.0, 1.0, 2.0])
    np.testing.assert_allclose(second.positions, poly([0.0, 1.0, 2.0])[0] + 1.0, atol=1e-15)
    np.testing.assert_array_equal(first.time_from_start, [0.0, 0.5, 1.25, 2.0])
    with pytest.raises(ts.ConfigError, match="no message 2"):
        ros.read_joint_trajectory(TWO, index=2)


def test_flow_style_message_info_and_wrappers():
    flow = (
        "header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: ''\n"
        "joint_names: [a, b]\n"
        "points: [{positions: [0.0, 1.0], velocities: [], accelerations: [], effort: [], "
        "time_from_start: {sec: 0, nanosec: 0}}, {positions: [1.0, 3.0], velocities: [], accelerations: [], "
        "effort: [], time_from_start: {sec: 2, nanosec: 0}}]\n---\n"
    )
    info = "source_timestamp: 1\nreceived_timestamp: 2\npublication_sequence_number: 1\n---\n"
    trajectory = ros.read_joint_trajectory(io.StringIO(info + flow))
    np.testing.assert_array_equal(trajectory.positions, [[0.0, 1.0], [1.0, 3.0]])
    # moveit_msgs/DisplayTrajectory (echo of /display_planned_path) holding one RobotTrajectory.
    body = flow.split("joint_names")[1].replace("\n---\n", "\n")
    display = "model_id: panda\ntrajectory:\n- joint_trajectory:\n    joint_names" + body.replace("\npoints", "\n    points")
    np.testing.assert_array_equal(ros.read_joint_trajectory(display).time_from_start, [0.0, 2.0])
    goal = "{trajectory: {joint_names: [a], points: [{positions: [0.0], time_from_start: {sec: 0}}, " \
        "{positions: [1.0], time_from_start: {sec: 1, nanosec: 5}}]}}"
    np.testing.assert_allclose(ros.read_joint_trajectory(goal).time_from_start, [0.0, 1.000000005], rtol=0, atol=0)


def test_joint_order_sorts_the_columns():
    path = ros.joint_trajectory_path(ECHO, joint_order=["panda_joint2", "panda_joint1"])
    q, _, _ = path.eval(1.25)
    np.testing.assert_allclose(q, poly([1.25])[0][0][::-1], atol=1e-12)
    with pytest.raises(ts.ConfigError, match="permutation") as err:
        ros.joint_trajectory_path(ECHO, joint_order=["panda_joint1", "panda_joint3"])
    assert err.value.field == "joint_order"


def edit(old, new):
    """The echo fixture with the first occurrence of ``old`` replaced by ``new``."""
    text = ECHO.read_text()
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize(
    ("text", "kind", "field", "message"),
    [
        # points[2] at 0.5 s, like points[1]: time does not increase.
        (edit("    sec: 1\n    nanosec: 250000000", "    sec: 0\n    nanosec: 500000000"), ts.ConfigError,
         "points[2].time_from_start", "0.5 s is not after points[1]'s 0.5 s"),
        (edit("  - -0.19375\n", ""), ts.ShapeError, "points[1].positions", "has length 1, expected 2"),
        (edit("  - 0.290625\n", "  - 0.290625\n  - 7.0\n"), ts.ShapeError, "points[1].velocities",
         "has length 3, expected 2"),
        (edit("  - 0.547900390625", "  - .nan"), ts.NonFiniteError, "points[2].positions[0]", "is nan"),
        (edit("  - 0.22499999999999998", "  - .inf"), ts.NonFiniteError, "points[1].accelerations[0]", "is inf"),
        (edit("  - 0.22499999999999998", "  - '<sequence>'"), ts.ConfigError, "points[1].accelerations[0]",
         "must be a number"),
        (edit("  velocities:\n  - 0.4541015625\n  - 0.38125\n", "  velocities: []\n"), ts.ConfigError,
         "points[2].velocities", "is empty but `points[0].velocities` is given"),
        (edit("    nanosec: 500000000", "    nanosec: 1500000000"), ts.ConfigError, "points[1].time_from_start",
         "nanosec in [0, 1e9)"),
        (edit("    nanosec: 500000000", "    nanosec: 0.5"), ts.ConfigError, "points[1].time_from_start",
         "must be integers"),
        (edit("- panda_joint2\n", "- panda_joint1\n"), ts.ConfigError, "joint_names", "duplicates"),
        # More points than --truncate-length: echo ends the list with '...'.
        (ECHO.read_text().split("- positions:\n  - 0.547")[0] + "- '...'\n---\n", ts.ShapeError, "points[2]",
         "echo with --full-length"),
        ("header:\n  frame_id: ''\njoint_names: [a]\npoints: []\n---\n", ts.ConfigError, "points",
         "needs at least 2 points, got 0"),
        ("data: 1.0\n---\n", ts.ConfigError, "points", "is this a trajectory_msgs/JointTrajectory"),
        ("points: [\n", ts.ConfigError, "yaml", "not YAML"),
        ("---\n", ts.ConfigError, "yaml", "holds no message"),
    ],
)
def test_errors_name_the_point_and_field(text, kind, field, message):
    with pytest.raises(kind) as err:
        ros.read_joint_trajectory(text)
    assert err.value.field == field
    assert message in str(err.value)
    assert str(err.value).startswith("<text>: ")


def test_errors_name_the_file_and_the_message(tmp_path):
    bad = tmp_path / "plan.yaml"
    bad.write_text(TWO.read_text().replace("  - -0.4\n", "  - .nan\n"))
    with pytest.raises(ts.NonFiniteError, match=r"plan.yaml, message 1: `points\[0\].velocities\[1\]`"):
        ros.read_joint_trajectory(bad, index=1)
    with pytest.raises(ts.ConfigError, match=r"missing.yaml: cannot be read: no such file") as err:
        ros.read_joint_trajectory(str(tmp_path / "missing.yaml"))
    assert err.value.field == "source"


def test_jtc_replay_with_a_constant_factor_runs_at_that_speed():
    trajectory = ros.read_joint_trajectory(ECHO)
    period, factor = 0.002, 0.5
    out = ros.jtc_replay(trajectory, np.full(1500, factor), period)
    np.testing.assert_allclose(out["traj_time"], factor * period * np.arange(1500), atol=1e-12)
    k = 900  # traj_time 0.9 s: the command is sampled one period ahead, at 0.902 s
    np.testing.assert_allclose(out["q"][k], poly([0.9 + period])[0][0], atol=1e-12)
    np.testing.assert_allclose(out["dq"][k], poly([0.9 + period])[1][0], atol=1e-12)  # not scaled by 0.5
    assert out["t"][k] == pytest.approx(k * period)
    with pytest.raises(ts.ConfigError) as err:
        ros.jtc_replay(trajectory, np.array([1.0, -0.1]), period)
    assert err.value.field == "factor"
