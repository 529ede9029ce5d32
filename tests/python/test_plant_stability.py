"""The simulated plant on every shipped arm and on a test arm with a light last link
(``tests/data/urdf/light_wrist.urdf``, 1.4e-4 kg·m² at its last joint): ``trajscale compare``'s
default grid (viscous friction up to 3 N·m·s/rad on every revolute joint, payload, torque limits)
finishes every run with the default ``[sim]`` (``integrator`` and ``substeps`` ``"auto"``), and
explicit RK4 at one step per period fails there with the one-line diagnosis naming the key to
change. The plant's forward dynamics (the articulated-body algorithm) is Pinocchio's ``aba``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from trajscale import compare, robots, scenario, simulate, tune

LIGHT_WRIST = Path(__file__).resolve().parents[1] / "data" / "urdf" / "light_wrist.urdf"
TREE = Path(__file__).resolve().parents[1] / "data" / "urdf" / "tree.urdf"
START = {"ur5": [0.0, -1.57, 1.57, -1.57, -1.57, 0.0], "panda": [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785], "iiwa": [0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0]}
START["light_wrist"] = START["panda"]


def write_scenario(tmp_path: Path, arm: str, sim: str = "") -> Path:
    """A 1.5 s joint motion of ``arm`` (0.4 rad on every joint and back), runs ``none`` and ``error``."""
    start = np.asarray(START[arm])
    points = [start.tolist(), (start + 0.4).tolist(), start.tolist()]
    robot = f'urdf = "{LIGHT_WRIST}"\ntool_frame = "panda_link7"' if arm == "light_wrist" else f'name = "{arm}"'
    text = f"""name = "plant_{arm}"
[robot]
{robot}
[path.waypoints]
times = [0.0, 0.75, 1.5]
points = {points}
boundary = "clamped"
[error]
space = "joint"
unit = "deg"
[scaler]
t_check = 0.05
[scaler.policy]
kind = "semi_constant"
e1 = 0.05
e2 = 0.5
speedup = 1.05
slowdown = 0.77
[sim]
extra_time = 0.3
{sim}
[unknowns]  # the grid compare used by default before scenarios had one, friction up to 3
payload = [0.0, 0.5, 1.0]
friction = [0.0, 1.5, 3.0]
limit_scale = [1.0, 0.8, 0.6]
[[runs]]
name = "none"
timing = "none"
[[runs]]
name = "error"
timing = "error"
"""
    path = tmp_path / f"{arm}.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("arm", [*robots.available(), "light_wrist"])
def test_the_default_compare_grid_finishes_on_every_arm(tmp_path, arm):
    path = write_scenario(tmp_path, arm)
    rows = compare.run(str(path), tmp_path / "out", threads=1, progress=False, figures=False, echo=False)
    # Its two runs and the error-based run's stretched twin at every point of the default grid.
    assert len(rows) == 3 * len(tune.unknowns_grid(scenario.load(str(path))))
    assert max(r["friction"] for r in rows) == 3.0
    bad = [r for r in rows if not (r["finished"] and np.isfinite(r["max_error"]))]
    assert not bad, bad


def test_one_rk4_step_per_period_on_the_light_wrist_names_the_time_joint_and_key(tmp_path):
    loaded = scenario.load(write_scenario(tmp_path, "light_wrist", 'integrator = "rk4"\nsubsteps = 1\n[plant.friction]\nviscous = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]'))
    with pytest.raises(scenario.ScenarioError) as caught:
        simulate(loaded, "none")
    message = str(caught.value)
    assert "\n" not in message.strip()
    for part in ("diverged at t = ", "joint 7", "sim.substeps", "ros34pw2"):
        assert part in message, message


HUGE_LIMITS = "torque_limits = [1e6, 1e6, 1e6, 1e6, 1e6, 1e6, 1e6]"


@pytest.mark.parametrize(
    "arm, table, key, cause",
    [
        # RK4 at one step per period, step × damping / inertia = 7.2 on the light wrist.
        ("light_wrist", 'integrator = "rk4"\nsubsteps = 1\n[plant.friction]\nviscous = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]', "sim.substeps", "damping / inertia is 7."),
        # The computed torque's sampled loop is unstable above ω·dt = 2/3 (K_d·dt = 3·ω·dt = 2).
        ("panda", f"[controller]\nomega = 700.0\n{HUGE_LIMITS}", "controller.omega", "unstable above ω·dt = 0.667"),
        # PD + gravity: above ω·dt = 1 (K_d·dt = 2·ω·dt = 2).
        ("panda", f'[controller]\nkind = "pd_gravity"\nomega = 1200.0\n{HUGE_LIMITS}', "controller.omega", "unstable above ω·dt = 1.000"),
        # A million kilograms at the flange: the mass matrix's condition number beyond 1e6.
        ("panda", "[plant.payload]\nmass = 1e6", "plant.payload.mass", "a payload of 1.000e6 kg"),
    ],
    ids=["friction", "computed_torque_gain", "pd_gravity_gain", "payload"],
)
def test_a_diverging_run_is_one_cli_line_naming_the_time_joint_cause_and_key(tmp_path, arm, table, key, cause):
    path = write_scenario(tmp_path, arm, table)
    text = path.read_text().replace('[[runs]]\nname = "error"\ntiming = "error"\n', "")
    path.write_text(text)
    cli = Path(sys.executable).with_name("trajscale")
    result = subprocess.run([str(cli), "run", str(path), "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert result.returncode == 1, result
    assert "Traceback" not in result.stderr
    failed = [line for line in result.stderr.splitlines() if ": failed: " in line]
    assert len(failed) == 1, result.stderr
    line = failed[0]
    assert f"{path}: {key}: " in line, line
    for part in ("diverged at t = ", "joint ", "likely cause: ", cause, key):
        assert part in line, line


@pytest.mark.parametrize("urdf", [*robots.available(), str(TREE), str(LIGHT_WRIST)], ids=lambda r: Path(r).stem)
def test_forward_dynamics_is_pinocchios_aba(urdf):
    pin = pytest.importorskip("pinocchio")
    ours = robots.load(urdf)
    model = pin.buildModelFromUrdf(ours.urdf_path)
    data = model.createData()
    rng = np.random.default_rng(12)
    lower, upper = ours.position_limits
    for _ in range(200):
        q = rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi))
        dq, tau = rng.uniform(-2, 2, ours.dof), rng.uniform(-20, 20, ours.dof)
        config = pin.neutral(model)  # a continuous joint is (cos q, sin q) there
        for joint, value in zip(model.joints[1:], q):
            config[joint.idx_q : joint.idx_q + joint.nq] = (np.cos(value), np.sin(value)) if joint.nq == 2 else value
        expected = pin.aba(model, data, config, dq, tau)
        got = ours.forward_dynamics(q, dq, tau)
        assert np.max(np.abs(got - expected)) <= 1e-9 * max(1.0, np.max(np.abs(expected)))
