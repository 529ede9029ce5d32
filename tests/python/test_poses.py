"""Poses, not points: the frame pose and the 6 × dof world-aligned Jacobian against Pinocchio's
``LOCAL_WORLD_ALIGNED`` frame Jacobian on every shipped robot, the test tree and arms from a
public description package (example-robot-data, when installed); the 6-D inverse kinematics and
pose paths checked with Pinocchio's forward kinematics; the pose error and the angular speed cap
from Python; ``trajscale run`` on a pose path with the pose error."""

import importlib.metadata
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import trajscale as ts
from trajscale import robots

pin = pytest.importorskip("pinocchio")

TREE = Path(__file__).parents[1] / "data" / "urdf" / "tree.urdf"
STATES = 200
RTOL = 1e-9


def public_arms() -> list[str]:
    """Arms of example-robot-data that trajscale does not ship (none if it is not installed)."""
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        return []
    wanted = ("xarm_description/urdf/xarm7.urdf", "z1_description/urdf/z1.urdf")
    return [str(f.locate()) for f in files if str(f).endswith(wanted)]


ROBOTS = [*robots.available(), str(TREE), *public_arms()]


def close(ours, theirs, rtol=RTOL):
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    scale = max(1.0, float(np.max(np.abs(theirs))))
    assert ours.shape == theirs.shape
    assert np.max(np.abs(ours - theirs)) <= rtol * scale, np.max(np.abs(ours - theirs)) / scale


def pin_config(model, q):
    """Our joint positions as Pinocchio's configuration (a continuous joint is (cos, sin))."""
    out = pin.neutral(model)
    for joint, value in zip(model.joints[1:], q):
        if joint.nq == 2:
            out[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
        else:
            out[joint.idx_q] = value
    return out


def random_q(robot, rng):
    lower, upper = robot.position_limits
    return rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi))


@pytest.fixture(params=ROBOTS, ids=lambda r: Path(r).stem)
def pair(request):
    ours = robots.load(request.param)
    return ours, pin.buildModelFromUrdf(ours.urdf_path)


def test_public_arms_are_found_when_installed():
    try:
        importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (pip install example-robot-data)")
    assert len(public_arms()) == 2


def test_frame_pose_and_pose_jacobian_match_pinocchio(pair):
    ours, model = pair
    data = model.createData()
    rng = np.random.default_rng(19)
    frames = [ours.tool_frame or ours.frame_names[-1], *ours.frame_names]
    for i in range(STATES):
        q = random_q(ours, rng)
        frame = frames[i % len(frames)]
        offset = rng.uniform(-0.2, 0.2, 3) if i % 2 else np.zeros(3)
        f = model.frames[model.getFrameId(frame, pin.FrameType.BODY)]
        name = f"{frame}+{i}"
        model.addFrame(
            pin.Frame(name, f.parentJoint, f.placement * pin.SE3(np.eye(3), offset), pin.FrameType.OP_FRAME)
        )
        data = model.createData()
        fid = model.getFrameId(name)
        qp = pin_config(model, q)
        pin.framesForwardKinematics(model, data, qp)
        position, rotation = ours.frame_pose(q, frame, offset)
        close(position, data.oMf[fid].translation)
        close(rotation, data.oMf[fid].rotation)
        jac = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)
        close(ours.frame_jacobian(q, frame, offset, kind="pose"), jac)
        close(ours.frame_jacobian(q, frame, offset), jac[:3])
        quaternion = pin.Quaternion(data.oMf[fid].rotation).coeffs()  # [x, y, z, w]
        close(ts._core.quaternion_from_rotation(rotation), quaternion * np.sign(quaternion[3] or 1.0))


def test_frame_jacobian_kind_is_checked():
    ur5 = robots.load("ur5")
    with pytest.raises(ts.ConfigError, match="kind"):
        ur5.frame_jacobian(np.zeros(6), kind="twist")


@pytest.mark.parametrize("name", ["ur5", "panda", "iiwa"])
def test_pose_ik_reaches_random_reachable_poses(name):
    robot = robots.load(name)
    model = pin.buildModelFromUrdf(robot.urdf_path)
    data = model.createData()
    fid = model.getFrameId(robot.tool_frame, pin.FrameType.BODY)
    rng = np.random.default_rng(20)
    solved = 0
    for _ in range(30):
        q_true = random_q(robot, rng)
        position, rotation = robot.frame_pose(q_true)
        quaternion = ts._core.quaternion_from_rotation(rotation)
        seed = q_true + rng.uniform(-0.3, 0.3, robot.dof)
        try:
            q = robot.inverse_kinematics(position, seed, orientation=quaternion, tolerance=1e-11)
        except ts.ConfigError as err:
            assert "singular" in str(err) or "out of reach" in str(err) or "limits" in str(err)
            continue
        solved += 1
        pin.framesForwardKinematics(model, data, q)
        reached = data.oMf[fid]
        assert np.linalg.norm(reached.translation - position) < 1e-9
        assert np.linalg.norm(pin.log3(reached.rotation.T @ rotation)) < 1e-9
    assert solved >= 27


def test_the_seed_orientation_is_held_along_a_circle_by_pinocchio():
    robot = robots.load("panda")
    seed = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    _, held = robot.frame_pose(seed)
    times, points = robots.circle([0.5, 0.0, 0.3], 0.05, [0, 0, 1], 3.0, 401)
    free = robot.cartesian_path(points, times, seed)
    posed = robot.cartesian_path(points, times, seed, orientations="seed")
    model = pin.buildModelFromUrdf(robot.urdf_path)
    data = model.createData()
    fid = model.getFrameId(robot.tool_frame, pin.FrameType.BODY)

    def turn(path):
        worst = 0.0
        for t in np.linspace(0, 3, 1201):
            pin.framesForwardKinematics(model, data, path.eval(t)[0])
            worst = max(worst, np.linalg.norm(pin.log3(held.T @ data.oMf[fid].rotation)))
        return worst

    # The position-only path lets the tool turn (the 10.6°); the pose path holds it.
    assert np.degrees(turn(free)) > 5.0
    assert turn(posed) < 1e-6


def test_the_shipped_circle_scenario_reaches_every_sample_at_the_posture_nearest_the_seed():
    """``panda_circle``'s joint path, knot by knot, through Pinocchio: the tool point on the
    circle's sample and the seed's orientation (1e-9), and the redundant arm's posture the one
    nearest the seed (the null-space part of ``seed − q`` vanishes, to the damping's 1e-6)."""
    robot = robots.load("panda")
    scenario = ts.scenario.builtin("panda_circle")
    path = scenario.joint_path("semi_constant")
    seed = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    times, points = robots.circle([0.5, 0.0, 0.3], 0.05, [0, 0, 1], 3.0, 401)
    model = pin.buildModelFromUrdf(robot.urdf_path)
    data = model.createData()
    fid = model.getFrameId(robot.tool_frame, pin.FrameType.BODY)
    pin.framesForwardKinematics(model, data, seed)
    held = data.oMf[fid].rotation.copy()
    far = 0.0
    for t, point in zip(times, points):
        q = path.eval(t)[0]
        pin.framesForwardKinematics(model, data, q)
        reached = data.oMf[fid]
        assert np.linalg.norm(reached.translation - point) < 1e-9, t
        assert np.linalg.norm(pin.log3(held.T @ reached.rotation)) < 1e-9, t
        jac = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        null = np.eye(7) - np.linalg.pinv(jac) @ jac
        assert np.linalg.norm(null @ (seed - q)) < 1e-6, t
        far = max(far, np.linalg.norm(seed - q))
    # The posture does move (so the last check has something to see).
    assert far > 0.5


def test_turning_and_per_vertex_orientations_follow_their_timing_law():
    robot = robots.load("ur5")
    seed = np.array([0.0, -1.2, 1.5, -1.9, -1.6, 3.0])
    start_p, start_r = robot.frame_pose(seed)
    start = ts._core.quaternion_from_rotation(start_r)
    times, points, quats = robots.circle_poses(start_p - [0.1, 0, 0], 0.1, [0, 0, 1], 2.0, start, samples=201)
    path = robot.cartesian_path(points, times, seed, orientations=quats)
    # Halfway round (σ = 1/2 at t = T/2) the tool has turned by π about z.
    _, r = robot.frame_pose(path.eval(1.0)[0])
    turned = np.array([[-1, 0, 0], [0, -1, 0], [0, 0, 1]]) @ start_r
    assert np.linalg.norm(pin.log3(r.T @ turned)) < 1e-6
    vertices = [start_p, start_p + [0, 0.1, 0]]
    tilt = ts._core.quaternion_from_rotation(pin.rpy.rpyToMatrix(0.3, 0, 0) @ start_r)
    times, points, quats = robots.polyline_poses(vertices, [start, tilt], 1.0, 50)
    # Both rest at the vertices: the slerp parameter is the position's minimum-jerk σ.
    np.testing.assert_allclose(np.diff(quats[:2], axis=0), 0.0, atol=1e-5)
    path = robot.cartesian_path(points, times, seed, orientations=quats)
    _, r = robot.frame_pose(path.eval(0.5)[0])
    half = pin.rpy.rpyToMatrix(0.15, 0, 0) @ start_r
    assert np.linalg.norm(pin.log3(r.T @ half)) < 1e-6
    with pytest.raises(ts.ConfigError, match="point 0 .*out of reach"):
        robot.cartesian_path(points + [3.0, 0, 0], times, seed, orientations=quats)


def test_a_tilt_about_the_tool_point_is_seen_by_the_pose_error_not_the_point_error():
    robot = robots.load("ur5")
    q = np.array([0.3, -1.2, 1.5, -1.9, -1.6, 0.4])
    tilted = q + [0, 0, 0, 0, 0, 0.02]  # the last joint turns the tool about its own point
    path = ts.Spline([0.0, 1.0], [q, q])
    errors = {}
    for name, error in [
        ("point", ts.TaskError(robot.frame_point(), scale=0.001)),
        ("pose", ts.TaskError(robot.frame_pose_map(angle_scale=1.0), scale=0.001)),
    ]:
        scaler = ts.TimeScaler(duration=1.0, t_check=0.1, policy=ts.SemiConstant(1.0, 2.0, 1.1, 0.8), initial_check=True)
        tracker = ts.TrackingScaler(path, scaler, error)
        tracker.update(0.0, tilted)
        errors[name] = tracker.last_error
    assert errors["point"] < 1e-9
    # 0.02 rad = 1.146°, 1 mm per degree, in % of 1 mm.
    assert errors["pose"] == pytest.approx(100 * np.degrees(0.02), rel=1e-9)


def test_an_angular_speed_cap_holds_on_the_reference():
    robot = robots.load("ur5")
    seed = np.array([0.0, -1.2, 1.5, -1.9, -1.6, 3.0])
    p0, r0 = robot.frame_pose(seed)
    times, points, quats = robots.circle_poses(p0 - [0.1, 0, 0], 0.1, [0, 0, 1], 2.0, ts._core.quaternion_from_rotation(r0))
    path = robot.cartesian_path(points, times, seed, orientations=quats)
    scaler = ts.TimeScaler(
        duration=2.0, t_check=0.05, policy=ts.SemiConstant(1.0, 2.0, 1.2, 0.8), rate_accel=5.0, rate_jerk=50.0
    )
    tracker = ts.TrackingScaler(path, scaler, ts.TaskError(robot.frame_point(), scale=0.01))
    w_max = 2.0
    tracker.set_caps(tool_angular_speed=w_max, rotation_map=robot.frame_rotation())
    dt, last, fastest, t = 1e-3, r0, 0.0, 0.0
    q = seed
    while not tracker.finished and t < 60:
        t += dt
        q = tracker.update(t, q)[0]
        _, r = robot.frame_pose(q)
        fastest = max(fastest, np.linalg.norm(pin.log3(last.T @ r)) / dt)
        last = r
    assert tracker.finished
    assert 0.8 * w_max < fastest <= w_max * (1 + 1e-6)
    with pytest.raises(ts.ConfigError, match="rotation_map"):
        tracker.set_caps(tool_angular_speed=w_max)


# The shared UR5 pose scenario (also read by crates/trajscale-scenario/tests/poses.rs), its
# polyline swapped for a CSV of poses.
UR5_POSES = (Path(__file__).resolve().parents[1] / "data" / "ur5_poses.toml").read_text()
POLYLINE = (
    "points = [[0.45, 0.11, 0.45], [0.45, 0.0, 0.4], [0.4, 0.0, 0.45]]\n"
    "quaternions = [[1.0, 0.0, 0.0, 0.0], [0.9659258, 0.258819, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]\n"
)
assert POLYLINE in UR5_POSES
POSE_SCENARIO = UR5_POSES.replace(POLYLINE, 'file = "poses.csv"\n')


def test_trajscale_run_on_a_pose_path_with_the_pose_error(tmp_path):
    rows = ["t,x,y,z,qx,qy,qz,qw"]
    for t in np.linspace(0, 1, 41):
        sigma = t**3 * (10 - 15 * t + 6 * t * t)
        # A line with the tool tilting by 0.3 rad about x (a quaternion per row).
        c, s = np.cos(0.15 * sigma), np.sin(0.15 * sigma)
        rows.append(f"{t},0.45,{0.11 - 0.05 * sigma},0.45,{c},{s},0,0")
    (tmp_path / "poses.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "s.toml").write_text(POSE_SCENARIO)
    run = subprocess.run(
        [sys.executable, "-m", "trajscale", "run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    text = json.dumps(summary)
    assert '"pose"' in text and "angle_scale" in text
    # A bad angle scale: one line naming the file and the key.
    (tmp_path / "s.toml").write_text(POSE_SCENARIO.replace("angle_scale = 1.0", "angle_scale = -1.0"))
    bad = subprocess.run(
        [sys.executable, "-m", "trajscale", "run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "bad")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert bad.returncode != 0
    assert "error.angle_scale" in bad.stderr and "Traceback" not in bad.stderr, bad.stderr
