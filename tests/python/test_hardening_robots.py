"""A robot trajscale does not ship, as a new user writes its scenario: a misspelt link name in
`[robot]` is one line naming the key and the links to choose from, without the core's own name
of the option (it read "robot.tool_frame: invalid `urdf.tool_frame`: the robot has no link ..."),
and a URDF file given as the robot's name says where it goes."""

import subprocess
import sys
from pathlib import Path

import pytest

import trajscale as ts

TRAJSCALE = str(Path(sys.executable).with_name("trajscale"))


def scenario(tmp_path: Path, robot: str) -> Path:
    """The shipped UR5 pick-and-place on a copy of the UR5's URDF, ``robot`` its other
    ``[robot]`` lines."""
    (tmp_path / "arm.urdf").write_text((Path(ts.__file__).parent / "data" / "robots" / "ur5.urdf").read_text())
    text = (Path(ts.__file__).parent / "scenarios" / "ur5_pick_place.toml").read_text()
    text = text.replace('name = "ur5"                     # tool frame tool0 (robots.toml)', f'urdf = "arm.urdf"\n{robot}')
    assert 'urdf = "arm.urdf"' in text
    (tmp_path / "s.toml").write_text(text)
    return tmp_path / "s.toml"


@pytest.mark.parametrize("key", ["tool_frame", "tip", "base"])
def test_a_misspelt_link_of_the_robot_is_one_line_naming_the_key_and_the_links(tmp_path, key):
    path = scenario(tmp_path, f'{key} = "tool_0"')
    run = subprocess.run([TRAJSCALE, "run", str(path), "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    line = run.stderr.strip()
    prefix = f"trajscale run: error: {path}: robot.{key}: the robot has no link `tool_0` (links: "
    assert line.startswith(prefix) and line.endswith(")") and "\n" not in line, line
    # Every link of the file, each once (its <link> elements; the model lists them depth first).
    links = [row.split('"')[1] for row in (tmp_path / "arm.urdf").read_text().splitlines() if row.strip().startswith("<link name=")]
    named = line.removeprefix(prefix).removesuffix(")").split(", ")
    assert sorted(named) == sorted(links) and len(links) == 11


def test_a_urdf_file_given_as_the_robots_name_says_where_it_goes(tmp_path):
    path = scenario(tmp_path, "")
    path.write_text(path.read_text().replace('urdf = "arm.urdf"', 'name = "arm.urdf"'))
    run = subprocess.run([TRAJSCALE, "run", str(path), "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    # before: robot.name: "arm.urdf" is not a shipped robot (have: positioning_tool, iiwa, panda, ur5)
    assert run.stderr.strip() == f'trajscale run: error: {path}: robot.name: names a shipped robot; a URDF file is urdf = "arm.urdf"'


BRANCHED = Path(__file__).parents[1] / "data" / "urdf" / "branched.urdf"

# The branched fixture (3 arm joints, then the head's) moving from rest to rest, two runs.
BRANCHED_SCENARIO = """name = "branched"
[robot]
urdf = "branched.urdf"
{robot}
[path.waypoints]
times = [0.0, 0.5]
points = [{points}]
boundary = "clamped"
[controller]
omega = 10.0
[error]
space = "tool"
unit = "mm"
[[runs]]
name = "none"
timing = "none"
[[runs]]
name = "error"
timing = "error"
"""


def branched(tmp_path: Path, robot: str = "", points: str = "[0.0, 0.2, 0.3, 0.0], [0.3, 0.5, 0.1, 0.2]") -> Path:
    (tmp_path / "branched.urdf").write_text(BRANCHED.read_text())
    (tmp_path / "s.toml").write_text(BRANCHED_SCENARIO.format(robot=robot, points=points))
    return tmp_path / "s.toml"


def test_a_run_warns_once_in_one_line_which_tool_frame_it_chose_among_equals(tmp_path):
    path = branched(tmp_path)
    run = subprocess.run([TRAJSCALE, "run", str(path), "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    lines = [line for line in run.stderr.splitlines() if "tool frame" in line]
    # before: no word of it, and the tool frame was the head's sonar (the last link depth first)
    assert lines == [
        f"trajscale run: warning: {path}: robot: tool frame `flange` chosen by default; `finger_tip` also end 3 joints "
        "from the root (set `tool_frame` or `tip`, in a scenario robot.tool_frame or robot.tip, to choose)"
    ], run.stderr
    quiet = subprocess.run(
        [TRAJSCALE, "run", str(branched(tmp_path, 'tool_frame = "flange"')), "--out", str(tmp_path / "out2")],
        capture_output=True, text=True, timeout=300,
    )
    assert quiet.returncode == 0 and "warning" not in quiet.stderr, quiet.stderr


def test_waypoints_with_too_few_joints_name_the_robots_joints(tmp_path):
    path = branched(tmp_path, points="[0.0, 0.2, 0.3], [0.3, 0.5, 0.1]")  # the arm's only
    run = subprocess.run([TRAJSCALE, "run", str(path), "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    # before: path.waypoints.points[0]: has 3 joints, the robot 4
    assert run.stderr.strip().splitlines()[-1] == (
        f"trajscale run: error: {path}: path.waypoints.points[0]: has 3 joints, the robot 4 (arm_joint_1, arm_joint_2, "
        "arm_joint_3, head_pan; hold one with robot.locked or end the chain with robot.tip)"
    )


@pytest.mark.parametrize("name", ["kinova.toml", "kinova.txt"])
def test_trajscale_robots_given_no_urdf_names_the_file_and_what_it_expected(tmp_path, name):
    path = tmp_path / name
    path.write_text('name = "kinova"\n[robot]\nurdf = "kinova.urdf"\n')
    run = subprocess.run([TRAJSCALE, "robots", str(path)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    # before: trajscale robots: error: invalid `urdf`: not a valid URDF: No elements found
    line = run.stderr.strip()
    assert "\n" not in line and line.startswith(f"trajscale robots: error: {path}: expected a URDF file"), line
    assert ("`trajscale run " in line) == name.endswith(".toml"), line
