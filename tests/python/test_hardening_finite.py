"""Issue 18, finite in, finite out, and what the standards say: dynamics under huge finite inputs
(were NaN), array-likes where the stubs promise them (were TypeErrors), a tampered pickle (was
restored with a rate above max_rate), joint limits on paths and starts (were simulated), URDF
attributes in single quotes (revolute joints were read as prismatic), whole numbers from grids
(were refused), huge scenario values (named the plant's mass matrix instead of the key)."""

import pickle
from pathlib import Path

import numpy as np
import pytest

import trajscale as ts

SCENARIOS = Path(ts.__file__).parent / "scenarios"
UR5 = (SCENARIOS / "ur5_pick_place.toml").read_text()
ONE_JOINT = """<robot name="r"><link name="base"/><link name="l1"><inertial><mass value="1"/>
<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0.2 0"/><axis xyz="1 0 0"/>
<limit lower="-1" upper="1" effort="10" velocity="1"/></joint></robot>"""


def one_run(text: str) -> str:
    return text.split("[[runs]]")[0] + '[[runs]]\nname = "none"\ntiming = "none"\n'


def urdf(tmp_path: Path, text: str, name: str = "r.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_huge_link_mass_is_refused_naming_the_link(tmp_path):
    with pytest.raises(ts.ConfigError, match=r"link `l1`: mass 1e308 kg"):
        ts.robots.load(urdf(tmp_path, ONE_JOINT.replace('mass value="1"', 'mass value="1e308"')))


def test_huge_velocities_and_payload_offsets_are_refused_naming_the_argument():
    robot = ts.robots.load("ur5")
    with pytest.raises(ts.ConfigError) as info:
        robot.inverse_dynamics(np.zeros(6), np.full(6, 1e200), np.zeros(6))
    assert info.value.field == "dq"
    with pytest.raises(ts.ConfigError) as info:
        robot.bias(np.zeros(6), np.full(6, 1e200))
    assert info.value.field == "dq"
    with pytest.raises(ts.ConfigError) as info:
        robot.with_payload(1.0, offset=[1e200, 0.0, 0.0])
    assert info.value.field in ("offset", "payload.offset")
    with pytest.raises(ts.ConfigError) as info:
        robot.with_payload(1e308)
    assert info.value.field == "payload.mass"


def test_the_largest_accepted_inputs_give_finite_results():
    robot = ts.robots.load("ur5")
    big = ts.robots.load("ur5").with_payload(1e9)
    for model in (robot, big):
        tau = model.inverse_dynamics(np.full(6, 1e6), np.full(6, 1e6), np.full(6, 1e12))
        assert np.all(np.isfinite(tau))
        assert np.all(np.isfinite(model.forward_dynamics(np.zeros(6), np.full(6, 1e6), np.full(6, 1e12))))


@pytest.mark.parametrize("convert", [list, tuple, lambda a: np.asarray(a, dtype=np.float32), lambda a: np.asarray(a)[::1]])
def test_multibody_methods_take_array_likes(convert):
    robot = ts.robots.load("ur5")
    q = np.array([0.1, -1.2, 1.0, -0.5, 0.3, 0.25])  # exact in float32? no: compare with the float32 values
    q_in = convert(q)
    q_ref = np.asarray(q_in, dtype=float)
    np.testing.assert_array_equal(robot.gravity(q_in), robot.gravity(q_ref))
    np.testing.assert_array_equal(robot.mass_matrix(q_in), robot.mass_matrix(q_ref))
    np.testing.assert_array_equal(robot.inverse_dynamics(q_in, convert(np.ones(6)), convert(np.zeros(6))), robot.inverse_dynamics(q_ref, np.ones(6), np.zeros(6)))
    np.testing.assert_array_equal(robot.frame_position(q_in), robot.frame_position(q_ref))


def governed_scaler():
    sc = ts.TimeScaler(4.0, 0.05, ts.Hyperbolic(5.0, 0.5, 1.5), rate_accel=2.0, rate_jerk=20.0, max_rate=1.5)
    sc.update(0.0, 0.0)
    sc.update(0.5, 0.0)
    return sc


def test_a_tampered_pickle_with_a_governed_rate_above_max_rate_is_refused():
    restore, args = governed_scaler().__reduce__()
    assert restore(*args).rate == governed_scaler().rate  # the untampered state restores
    args = list(args)
    governor = list(args[10])
    governor[3] = 50.0  # the governed rate, above max_rate = 1.5
    args[10] = tuple(governor)
    with pytest.raises(ts.ConfigError) as info:
        restore(*args)
    assert info.value.field == "rate"


def test_waypoints_and_starts_beyond_the_joint_limits_are_refused_unless_allowed(tmp_path):
    beyond = one_run(UR5).replace("[0.0, -1.57, 1.57, -1.57, -1.57, 0.0],", "[0.0, -1.57, 1.57, -1.57, -1.57, 50.0],", 1)
    (tmp_path / "s.toml").write_text(beyond)
    with pytest.raises(ts.ScenarioError) as info:
        ts.scenario.load(tmp_path / "s.toml").evaluate("none", [{}], None, 1)
    assert info.value.field == "path.waypoints.points[0][5]"
    assert "wrist_3_joint" in str(info.value) and "allow_beyond_limits" in str(info.value)
    allowed = beyond.replace("[path.waypoints]", "[path]\nallow_beyond_limits = true\n\n[path.waypoints]")
    (tmp_path / "a.toml").write_text(allowed)
    (result,) = ts.scenario.load(tmp_path / "a.toml").evaluate("none", [{}], None, 1)
    assert "error" not in result
    start = one_run(UR5) + "\n[sim]\nstart = [0.0, -1.57, 1.57, -1.57, -1.57, -40.0]\n"
    (tmp_path / "start.toml").write_text(start)
    with pytest.raises(ts.ScenarioError) as info:
        ts.scenario.load(tmp_path / "start.toml").evaluate("none", [{}], None, 1)
    assert info.value.field == "sim.start[5]"


def test_single_quoted_urdf_attributes_keep_revolute_joints_revolute(tmp_path):
    urdf(tmp_path, ONE_JOINT.replace('"', "'"), "sq.urdf")
    (tmp_path / "sq.toml").write_text(
        'name = "sq"\n[robot]\nurdf = "sq.urdf"\n[path.waypoints]\ntimes = [0, 1]\npoints = [[0], [0.5]]\n'
        '[error]\nspace = "joint"\nunit = "deg"\n[[runs]]\nname = "a"\ntiming = "none"\n'
    )
    assert ts.scenario.load(tmp_path / "sq.toml").robot("a")[3] == [True]


def test_a_huge_payload_names_its_key(tmp_path):
    (tmp_path / "s.toml").write_text(one_run(UR5).replace("mass = 2.0", "mass = 1e300"))
    with pytest.raises(ts.ScenarioError) as info:
        ts.scenario.load(tmp_path / "s.toml").evaluate("none", [{}], None, 1)
    assert info.value.field == "plant.payload.mass"


def test_whole_numbers_from_grids_are_taken_and_fractions_refused():
    loaded = ts.scenario.builtin("ur5_pick_place")
    fast, slow = loaded.evaluate("none", [{"sim.substeps": 1.0}, {"sim.substeps": 2.0}], None, 1)
    assert "error" not in fast and "error" not in slow
    (nearest,) = loaded.evaluate("nearest", [{"scaler.nearest.samples": 200.0}], None, 1)
    assert "error" not in nearest
    with pytest.raises(ts.ScenarioError) as info:
        loaded.check("none", [{"sim.substeps": 1.5}])
    assert info.value.field == "sim.substeps" and "whole number" in str(info.value)
