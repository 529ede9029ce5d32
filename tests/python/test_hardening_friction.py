"""Issue 15, a sweep's friction over a scenario's `plant.friction = "urdf"`: the swept part
(`plant.friction.viscous`, `coulomb`, or the `friction` unknown) replaces the URDF's, the other
part stays the URDF's (before: "plant.friction: is a value, not a table", and `compare` with the
scenario's own [unknowns] could not run). Each case is checked against the same run with the
friction written out in full, from the values the test put in the URDF."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

import trajscale as ts

TRAJSCALE = str(Path(sys.executable).with_name("trajscale"))
DATA = Path(ts.__file__).parent
#: What the test writes into each revolute joint's <dynamics> [N·m·s/rad, N·m].
DAMPING = [0.4, 0.5, 0.3, 0.2, 0.1, 0.05]
COULOMB = [0.3, 0.2, 0.25, 0.1, 0.05, 0.02]


def with_dynamics(urdf: str) -> str:
    joints = iter(zip(DAMPING, COULOMB))

    def add(match):
        d, c = next(joints)
        return f'{match.group(0)}\n    <dynamics damping="{d}" friction="{c}"/>'

    return re.sub(r'<joint name="[a-z_0-9]+" type="revolute">', add, urdf)


def scenario(friction: str) -> str:
    text = (DATA / "scenarios" / "ur5_pick_place.toml").read_text()
    text = text.replace('name = "ur5"                     # tool frame tool0 (robots.toml)', 'urdf = "arm.urdf"\ntool_frame = "tool0"')
    return text.replace("[plant.payload]", f"{friction}\n\n[plant.payload]", 1)


@pytest.fixture
def folder(tmp_path):
    urdf = with_dynamics((DATA / "data" / "robots" / "ur5.urdf").read_text())
    assert urdf.count("<dynamics") == 6
    (tmp_path / "arm.urdf").write_text(urdf)
    (tmp_path / "urdf.toml").write_text(scenario('[plant]\nfriction = "urdf"'))
    return tmp_path


def explicit(folder: Path, viscous, coulomb) -> ts.scenario.Scenario:
    path = folder / "explicit.toml"
    path.write_text(scenario(f"[plant.friction]\nviscous = {list(viscous)}\ncoulomb = {list(coulomb)}"))
    return ts.scenario.load(path)


def metrics(loaded, overrides):
    (r,) = loaded.evaluate("semi_constant", [overrides], None, 1)
    assert "error" not in r, r
    return r["travel_time"], r["max_error"], r["rms_error"]


def test_urdf_friction_is_the_files_dynamics(folder):
    assert metrics(ts.scenario.load(folder / "urdf.toml"), {}) == metrics(explicit(folder, DAMPING, COULOMB), {})


@pytest.mark.parametrize(
    "override, viscous, coulomb",
    [
        ({"plant.friction.viscous": [1.5] * 6}, [1.5] * 6, COULOMB),
        ({"plant.friction.coulomb": [0.0] * 6}, DAMPING, [0.0] * 6),
        ({"friction": 1.5}, [1.5] * 6, COULOMB),  # the unknown: viscous on every revolute joint
    ],
)
def test_a_swept_part_replaces_the_urdfs_and_the_other_part_stays(folder, override, viscous, coulomb):
    got = metrics(ts.scenario.load(folder / "urdf.toml"), override)
    assert got == metrics(explicit(folder, viscous, coulomb), {})
    assert got != metrics(explicit(folder, DAMPING, COULOMB), {})  # the override did change the run


def test_a_runs_own_friction_table_over_a_urdf_scenario_replaces_that_part(folder):
    text = (folder / "urdf.toml").read_text() + '\n[[runs]]\nname = "mine"\ntiming = "error"\nplant.friction.viscous = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0]\n'
    (folder / "run.toml").write_text(text)
    loaded = ts.scenario.load(folder / "run.toml")
    friction = ts.scenario.settings(loaded, "mine")["plant"]["friction"]
    assert friction["urdf"] is True and friction["viscous"] == [2.0] * 6 and "coulomb" not in friction
    (r,) = loaded.evaluate("mine", [{}], None, 1)
    (expected,) = explicit(folder, [2.0] * 6, COULOMB).evaluate("semi_constant", [{}], None, 1)
    assert r["max_error"] == expected["max_error"]


def test_sweep_and_compare_run_friction_over_a_urdf_scenario(folder):
    pytest.importorskip("pyarrow")
    sweep = subprocess.run([TRAJSCALE, "sweep", folder / "urdf.toml", "--grid", "friction=0,1.5", "--out", folder / "s", "--no-progress"], capture_output=True, text=True, timeout=300)
    assert sweep.returncode == 0, sweep.stderr
    compare = subprocess.run([TRAJSCALE, "compare", folder / "urdf.toml", "--payload", "0", "--friction", "0,1.5", "--limit-scale", "1", "--out", folder / "c"], capture_output=True, text=True, timeout=600)
    assert compare.returncode in (0, 1), compare.stderr  # 1: a run failed alone (its line), not the whole command
    assert "is a value, not a table" not in compare.stderr
    assert (folder / "c").is_dir()
