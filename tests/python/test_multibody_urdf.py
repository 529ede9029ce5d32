"""URDF coverage against Pinocchio: a two-arm robot with 15 coordinates and mimic grippers
(``buildModelFromUrdf(..., mimic=True)``), a sub-chain with locked joints (``buildReducedModel``),
inertias negative within rounding (warned) or beyond it (refused), the default tool frame, and
the joints' kinds and ``<dynamics>`` read from the file."""

import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import trajscale as ts
from trajscale import robots

pin = pytest.importorskip("pinocchio")
from pinocchio_reference import Pin, close, random_states  # noqa: E402

DUAL_ARM = Path(__file__).parents[1] / "data" / "urdf" / "dual_arm.urdf"
STATES = 100


def agree(ours, theirs, frames, seed):
    """Dynamics, kinematics and Jacobians of `ours` equal Pinocchio's `theirs`."""
    for i, (q, dq, ddq) in enumerate(random_states(ours, np.random.default_rng(seed), STATES)):
        tau = theirs.rnea(q, dq, ddq)
        close(ours.inverse_dynamics(q, dq, ddq), tau)
        mass = theirs.crba(q)
        close(ours.mass_matrix(q), mass)
        close(ours.gravity(q), theirs.rnea(q, 0 * dq, 0 * dq))
        bias = theirs.rnea(q, dq, 0 * dq)
        close(ours.bias(q, dq), bias)
        close(ours.forward_dynamics(q, dq, tau), np.linalg.solve(mass, tau - bias))
        frame = frames[i % len(frames)]
        p, jac = theirs.point(q, frame)
        close(ours.frame_position(q, frame), p)
        close(ours.frame_jacobian(q, frame), jac)


def load_quietly(path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", robots.URDFWarning)
        return robots.load(path, **options)


def test_fifteen_coordinates_with_mimic_grippers_match_pinocchio():
    ours = load_quietly(DUAL_ARM)
    theirs = Pin(pin.buildModelFromUrdf(str(DUAL_ARM), mimic=True))
    assert ours.dof == theirs.model.nv == 15
    assert ours.joint_names == [n for n, j in zip(theirs.model.names[1:], theirs.model.joints[1:]) if j.nv == 1]
    assert "left_finger_b_joint" not in ours.joint_names  # a mimic joint is no coordinate
    frames = ["left_tool", "right_tool", "left_finger_b", "right_finger_b", "torso", "right_upper"]
    agree(ours, theirs, frames, seed=1)


def test_a_sub_chain_with_locked_joints_matches_pinocchios_reduced_model():
    locked = {"left_elbow_joint": 0.4}
    ours = load_quietly(DUAL_ARM, base="torso", tip="left_tool", locked=locked)
    assert ours.joint_names == [
        "left_shoulder_pan_joint",
        "left_shoulder_lift_joint",
        "left_upper_joint",
        "left_forearm_joint",
        "left_wrist_joint",
    ]
    assert ours.tool_frame == "left_tool"
    # Pinocchio's full model (mimic joints as their own coordinates), every other joint locked:
    # at 0, the mimic fingers where their leader at 0 puts them, the elbow at 0.4.
    full = pin.buildModelFromUrdf(str(DUAL_ARM))
    reference = pin.neutral(full)
    lock_at = {"left_finger_b_joint": 0.8 * 0.0 + 0.005, **locked}
    lock = []
    for jid in range(1, full.njoints):
        name = full.names[jid]
        if name in ours.joint_names:
            continue
        lock.append(jid)
        joint = full.joints[jid]
        reference[joint.idx_q] = lock_at.get(name, 0.0)
        if joint.nq == 2:
            reference[joint.idx_q : joint.idx_q + 2] = np.cos(lock_at.get(name, 0.0)), np.sin(lock_at.get(name, 0.0))
    reduced = pin.buildReducedModel(full, lock, reference)
    assert list(reduced.names[1:]) == ours.joint_names
    agree(ours, Pin(reduced), ["left_tool", "left_wrist", "right_tool", "left_finger_b"], seed=2)


def test_the_other_arm_locked_keeps_its_mass():
    free = load_quietly(DUAL_ARM, tip="left_tool")
    held = load_quietly(DUAL_ARM, tip="left_tool", locked={"right_elbow_joint": 1.0})
    q = np.full(free.dof, 0.2)
    # The torso carries the right arm: moving its elbow changes the torso's inertia.
    assert free.dof == held.dof == 7
    assert abs(free.mass_matrix(q)[0, 0] - held.mass_matrix(q)[0, 0]) > 1e-3


def test_inertia_negative_within_rounding_is_warned_beyond_it_refused():
    with pytest.warns(robots.URDFWarning, match=r"right_upper.*-3\.5\d*e-8"):
        robots.load(DUAL_ARM)
    xml = DUAL_ARM.read_text(encoding="utf-8").replace('ixy="0.010500035"', 'ixy="0.0120"')
    with pytest.raises(ts.ConfigError, match=r"link `right_upper`.*eigenvalue -1\.5\d*e-3.*impossible") as err:
        robots.Multibody.from_urdf(xml)
    assert err.value.field == "urdf.link"


def test_a_users_urdf_gets_the_chains_tip_as_tool_frame():
    model = load_quietly(DUAL_ARM)
    assert model.tool_frame == model.frame_names[-1]
    loaded = model.with_payload(2.0, model.tool_frame, [0.0, 0.0, 0.05])
    assert loaded.mass_matrix(np.zeros(model.dof))[0, 0] > model.mass_matrix(np.zeros(model.dof))[0, 0]
    assert load_quietly(DUAL_ARM, tip="right_tool").tool_frame == "right_tool"


def test_joint_kinds_and_dynamics_are_the_files():
    model = load_quietly(DUAL_ARM)
    joints = {j.get("name"): j for j in ET.parse(DUAL_ARM).getroot().findall("joint")}
    damping, friction = model.joint_dynamics
    for k, name in enumerate(model.joint_names):
        joint = joints[name]
        kind = "prismatic" if joint.get("type") == "prismatic" else "revolute"
        assert model.joint_kinds[k] == kind
        dyn = joint.find("dynamics")
        d = float(dyn.get("damping")) if dyn is not None else 0.0
        f = float(dyn.get("friction")) if dyn is not None else 0.0
        # A mimic finger's <dynamics> (damping 1, friction 0.5) acts through its leader.
        multiplier = {"left_finger_a_joint": 0.8, "right_finger_a_joint": 1.0}.get(name, 0.0)
        d, f = d + multiplier**2 * 1.0, f + multiplier * 0.5
        assert damping[k] == pytest.approx(d, abs=1e-15) and friction[k] == pytest.approx(f, abs=1e-15)


@pytest.mark.parametrize(
    ("options", "field", "needle"),
    [
        ({"base": "nowhere"}, "urdf.base", "no link `nowhere`"),
        ({"tip": "left_tool", "base": "right_mount"}, "urdf.tip", "not below the base link `right_mount`"),
        ({"locked": {"elbow": 0.0}}, "urdf.locked", "no joint `elbow`"),
        ({"locked": {"left_elbow_joint": 9.0}}, "urdf.locked", "outside its limits"),
        ({"locked": {"left_finger_b_joint": 0.0}}, "urdf.locked", "lock `left_finger_a_joint` instead"),
        ({"locked": {"left_mount_joint": 0.0}}, "urdf.locked", "is fixed"),
        ({"tool_frame": "hand"}, "urdf.tool_frame", "no link `hand`"),
    ],
)
def test_bad_chain_options_name_the_option(options, field, needle):
    with pytest.raises(ts.ConfigError, match=needle) as err:
        load_quietly(DUAL_ARM, **options)
    assert err.value.field == field


def test_trajscale_robots_prints_what_was_read_from_a_urdf():
    run = subprocess.run(
        [sys.executable, "-m", "trajscale", "robots", str(DUAL_ARM)], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr
    out = run.stdout
    assert out.startswith("dual_arm: 15 joints, tool frame right_tool")
    assert "left_wrist_joint" in out and "-inf" in out  # the continuous joint, unbounded
    assert "left_finger_b_joint          prismatic mimics left_finger_a_joint" in out
    assert "warning: link `right_upper`: its rotational inertia has the eigenvalue -3.500e-8" in out
    for line in ("ignored: 1 <transmission>", "ignored: 1 <gazebo>", "ignored: 2 <safety_controller> in <joint>"):
        assert line in out


def test_joint_axes_in_any_direction_match_pinocchio(tmp_path):
    """Each body frame is turned at build so that its joint axis is z (exactly for coordinate
    axes): the Panda with its seven axes along negative coordinate axes and skew directions, one
    joint prismatic, against Pinocchio (its ABA as well)."""
    tree = ET.parse(robots.load("panda").urdf_path)
    axes = ["0 0 -1", "1 0 0", "0 -1 0", "-1 0 0", "0.3 -0.5 0.8", "0 2 2", "-0.2 0.1 -0.9"]
    moving = [j for j in tree.getroot().iter("joint") if j.get("type") in ("revolute", "continuous")]
    assert len(moving) == len(axes)
    for joint, axis in zip(moving, axes, strict=True):
        joint.find("axis").set("xyz", axis)
    moving[3].set("type", "prismatic")
    path = tmp_path / "panda_axes.urdf"
    tree.write(path)
    ours = robots.load(path)
    assert ours.joint_kinds[3] == "prismatic"
    theirs = Pin(pin.buildModelFromUrdf(str(path)))
    agree(ours, theirs, [ours.tool_frame, "panda_link4", "panda_link6"], seed=3)
    for q, dq, ddq in random_states(ours, np.random.default_rng(4), 20):
        tau = theirs.rnea(q, dq, ddq)
        close(ours.forward_dynamics(q, dq, tau), pin.aba(theirs.model, theirs.data, theirs.config(q), dq, tau), 1e-7)
