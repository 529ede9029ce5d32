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
