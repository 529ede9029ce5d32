"""URDF multibody models against Pinocchio: every shipped robot and a test tree (prismatic,
continuous, branches, fixed links) at a few hundred random states; inverse kinematics and
Cartesian paths; bad URDFs and bad input give typed errors naming the culprit."""

import re
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest

import trajscale as ts
from trajscale import robots

pin = pytest.importorskip("pinocchio")
from pinocchio_reference import Pin, close, random_states  # noqa: E402

TREE = Path(__file__).parents[1] / "data" / "urdf" / "tree.urdf"
ROBOTS = [*robots.available(), str(TREE)]
STATES = 300
RTOL, RTOL_FD = 1e-9, 1e-7


@pytest.fixture(params=ROBOTS, ids=lambda r: Path(r).stem)
def pair(request):
    ours = robots.load(request.param)
    return ours, Pin(pin.buildModelFromUrdf(ours.urdf_path))


def test_joint_order_and_limits_match_pinocchio(pair):
    ours, theirs = pair
    model = theirs.model
    assert ours.joint_names == list(model.names)[1:]
    assert ours.dof == model.nv
    lower, upper = ours.position_limits
    for k, joint in enumerate(model.joints[1:]):
        if joint.nq == 1:  # Pinocchio's continuous joints have (cos, sin) limits
            assert lower[k] == model.lowerPositionLimit[joint.idx_q]
            assert upper[k] == model.upperPositionLimit[joint.idx_q]
        else:
            assert lower[k] == -np.inf and upper[k] == np.inf
    np.testing.assert_array_equal(ours.velocity_limits, model.velocityLimit)
    np.testing.assert_array_equal(ours.torque_limits, model.effortLimit)
    assert set(ours.frame_names) == {f.name for f in model.frames if f.type == pin.FrameType.BODY}


def test_dynamics_match_pinocchio(pair):
    ours, theirs = pair
    rng = np.random.default_rng(7)
    for q, dq, ddq in random_states(ours, rng, STATES):
        tau = theirs.rnea(q, dq, ddq)
        close(ours.inverse_dynamics(q, dq, ddq), tau, RTOL)
        close(ours.mass_matrix(q), theirs.crba(q), RTOL)
        close(ours.forward_dynamics(q, dq, tau), ddq, RTOL_FD)
        close(ours.gravity(q), theirs.rnea(q, 0 * dq, 0 * dq), RTOL)
        close(ours.bias(q, dq), theirs.rnea(q, dq, 0 * dq), RTOL)


def test_frame_positions_and_jacobians_match_pinocchio(pair):
    ours, theirs = pair
    rng = np.random.default_rng(8)
    frames = [ours.tool_frame or ours.frame_names[-1], *ours.frame_names]
    for i, (q, _, _) in enumerate(random_states(ours, rng, STATES)):
        frame = frames[i % len(frames)]
        offset = rng.uniform(-0.2, 0.2, 3) if i % 2 else np.zeros(3)
        p, jac = theirs.point(q, frame, offset)
        close(ours.frame_position(q, frame, offset), p, RTOL)
        close(ours.frame_jacobian(q, frame, offset), jac, RTOL)


def test_payload_matches_pinocchio(pair):
    ours, theirs = pair
    frame = ours.tool_frame or "tool"
    mass, offset = 1.7, np.array([0.02, -0.03, 0.1])
    loaded = ours.with_payload(mass, frame, offset)
    model = theirs.model.copy()
    f = model.frames[model.getFrameId(frame)]
    model.inertias[f.parentJoint] += f.placement.act(pin.Inertia(mass, offset, np.zeros((3, 3))))
    reference = Pin(model)
    rng = np.random.default_rng(9)
    for q, dq, ddq in random_states(ours, rng, STATES // 3):
        tau = reference.rnea(q, dq, ddq)
        close(loaded.inverse_dynamics(q, dq, ddq), tau, RTOL)
        close(loaded.mass_matrix(q), reference.crba(q), RTOL)
        close(loaded.forward_dynamics(q, dq, tau), ddq, RTOL_FD)
    # The unloaded model is unchanged, and differs from the loaded one.
    q = np.full(ours.dof, 0.3)
    close(ours.mass_matrix(q), theirs.crba(q), RTOL)
    assert not np.allclose(loaded.mass_matrix(q), ours.mass_matrix(q))


@pytest.mark.parametrize("name", robots.available())
def test_inverse_kinematics_reaches_a_reachable_target(name):
    robot = robots.load(name)
    rng = np.random.default_rng(10)
    lower, upper = robot.position_limits
    for _ in range(5):
        q_goal = rng.uniform(0.8 * lower + 0.2 * upper, 0.2 * lower + 0.8 * upper)
        target = robot.frame_position(q_goal)
        seed = np.clip(q_goal + rng.uniform(-0.3, 0.3, robot.dof), lower, upper)
        q = robot.inverse_kinematics(target, seed)
        assert np.linalg.norm(robot.frame_position(q) - target) < 1e-6
        assert np.all(q >= lower) and np.all(q <= upper)


def test_inverse_kinematics_names_an_unreachable_target():
    robot = robots.load("ur5")
    with pytest.raises(ts.ConfigError, match="out of reach") as err:
        robot.inverse_kinematics([3.0, 0.0, 0.5], np.zeros(robot.dof))
    assert err.value.field == "target"


def test_cartesian_circle_becomes_a_joint_path_that_follows_it():
    robot = robots.load("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    center = robot.frame_position(q0) + np.array([0.0, 0.05, 0.0])
    times, points = robots.circle(center, 0.05, [0.0, 0.0, 1.0], duration=2.0, samples=201)
    np.testing.assert_allclose(np.linalg.norm(points - center, axis=1), 0.05, atol=1e-12)
    path = robot.cartesian_path(points, times, q0)
    assert isinstance(path, ts.Spline) and path.duration == pytest.approx(2.0)
    # At the samples exactly, and between them within the spline's error.
    q, _, _ = path.sample(times)
    reached = np.array([robot.frame_position(qi) for qi in q])
    assert np.max(np.linalg.norm(reached - points, axis=1)) < 1e-6
    mid = 0.5 * (times[1:] + times[:-1])
    q_mid, _, _ = path.sample(mid)
    off = [abs(np.linalg.norm(robot.frame_position(qi) - center) - 0.05) for qi in q_mid]
    assert max(off) < 1e-4


def test_cartesian_path_names_the_point_out_of_reach():
    robot = robots.load("ur5")
    vertices = [[0.4, 0.1, 0.3], [0.4, 0.3, 0.3], [0.4, 0.3, 0.5]]
    times, points = robots.polyline(vertices, duration=3.0, samples_per_segment=4)
    points[5] = [2.5, 0.0, 0.4]
    q_seed = np.array([0.0, -1.2, 1.5, -1.9, -1.6, 0.0])
    with pytest.raises(ts.ConfigError, match=r"point 5 .*out of reach") as err:
        robot.cartesian_path(points, times, q_seed)
    assert err.value.field == "path.points"


def test_frame_point_is_a_native_task_map():
    robot = robots.load("iiwa")
    task = robot.frame_point()
    q = np.linspace(-0.5, 0.5, robot.dof)
    assert task.dim == 3 and task.dof == robot.dof
    np.testing.assert_array_equal(task(q), robot.frame_position(q))
    ts.TaskError(task, scale=0.1)


MALFORMED = {
    "floating": ('<joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>', "free"),
    "planar": ('<joint name="flat" type="planar"><parent link="a"/><child link="b"/></joint>', "flat"),
    "mimic": (
        '<joint name="twin" type="revolute"><parent link="a"/><child link="b"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="other"/></joint>',
        "twin",
    ),
    "missing parent": ('<joint name="j" type="fixed"><parent link="nowhere"/><child link="b"/></joint>', "nowhere"),
}


@pytest.mark.parametrize("case", MALFORMED, ids=list(MALFORMED))
def test_malformed_urdf_names_the_joint_or_link(case):
    joint, name = MALFORMED[case]
    link = '<link name="{}"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
    xml = f'<robot name="bad">{link.format("a")}{link.format("b")}{joint}</robot>'
    with pytest.raises(ts.ConfigError, match=name) as err:
        robots.Multibody.from_urdf(xml)
    assert err.value.field.startswith("urdf")


def test_bad_calls_raise_typed_errors():
    robot = robots.load("ur5")
    with pytest.raises(ts.ShapeError):
        robot.inverse_dynamics(np.zeros(5), np.zeros(6), np.zeros(6))
    with pytest.raises(ts.NonFiniteError):
        robot.mass_matrix(np.array([0, 0, np.nan, 0, 0, 0.0]))
    with pytest.raises(ts.ConfigError, match="no frame `hand`") as err:
        robot.frame_position(np.zeros(6), "hand")
    assert err.value.field == "frame"
    with pytest.raises(ts.ConfigError) as err:
        robot.with_payload(-1.0)
    assert err.value.field == "payload.mass"
    with pytest.raises(ts.ConfigError) as err:
        robots.load("no_such_robot")
    assert err.value.field == "robot"


def test_a_users_urdf_loads_by_path(tmp_path):
    path = tmp_path / "mine.urdf"
    path.write_text(TREE.read_text())
    robot = robots.load(path)
    # Its tool frame is the chain's tip: the last link depth first.
    assert robot.urdf_path == str(path.resolve()) and robot.tool_frame == robot.frame_names[-1] == "tool"
    np.testing.assert_array_equal(robot.frame_position(np.zeros(robot.dof)), robot.frame_position(np.zeros(robot.dof), "tool"))


def test_your_urdf_example_runs(monkeypatch):
    """The README points at examples/03_your_urdf.py for a user's robot; it runs on the Panda's file."""
    example = Path(__file__).parents[2] / "examples" / "03_your_urdf.py"
    monkeypatch.setattr(sys, "argv", [str(example)])
    namespace = runpy.run_path(str(example), run_name="__main__")
    assert isinstance(namespace["path"], ts.Spline) and namespace["tau"].shape == (7,)
    assert namespace["on_circle"] < 1e-6  # the IK put the tool on the circle [m]
