"""Issue 18, files and sizes under hostile input: URDF nesting, FIFOs, sample and cell counts,
YAML alias bombs, deep YAML, duplicate keys, out-of-range numbers and encodings. Before the fix
these crashed (stack overflow, allocation abort), hung (a FIFO, a huge count) or ended in a bare
traceback; each now ends in a typed error naming the field and the bound.

Cases that could crash or hang run in a subprocess with a time and memory limit.
"""

import os
import resource
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import trajscale as ts

SCENARIOS = Path(ts.__file__).parent / "scenarios"
UR5 = (SCENARIOS / "ur5_pick_place.toml").read_text()
TRAJSCALE = str(Path(sys.executable).with_name("trajscale"))

PRELUDE = """
import numpy as np, trajscale as ts
def expect(error_type, field, action):
    try:
        action()
    except error_type as err:
        assert getattr(err, "field", field) == field, (err, getattr(err, "field", None))
        print("OK", " ".join(str(err).split()))
    else:
        raise SystemExit("no error")
"""


def _limits():
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))


def child(argv, timeout=60.0) -> subprocess.CompletedProcess:
    """Runs ``argv`` with a 4 GiB address-space limit; a hang fails the test at ``timeout``."""
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout, preexec_fn=_limits, stdin=subprocess.DEVNULL)


def typed(body: str, timeout: float = 60.0) -> str:
    """Runs ``body`` (which calls ``expect``) in a child; returns the error's message."""
    result = child([sys.executable, "-c", PRELUDE + textwrap.dedent(body)], timeout)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.startswith("OK"), result.stdout + result.stderr
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr
    return result.stdout[3:].strip()


def one_line(argv, timeout: float = 60.0) -> str:
    """The CLI's single error line (exit status 2, no traceback)."""
    result = child([TRAJSCALE, *argv], timeout)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]


def one_run(text: str) -> str:
    """The scenario with its runs replaced by one untimed run (fast)."""
    return text.split("[[runs]]")[0] + '[[runs]]\nname = "none"\ntiming = "none"\n'


def deep_urdf(tmp_path: Path) -> Path:
    path = tmp_path / "deep.urdf"
    path.write_text('<robot name="r">' + "<a>" * 50_000 + "</a>" * 50_000 + "</robot>")
    return path


def test_a_deeply_nested_urdf_is_refused_by_robots_load(tmp_path):
    message = typed(f"expect(ts.ConfigError, 'urdf', lambda: ts.robots.load({str(deep_urdf(tmp_path))!r}))")
    assert "nest deeper than 64 levels" in message


def test_a_deeply_nested_urdf_is_refused_by_trajscale_run(tmp_path):
    deep_urdf(tmp_path)
    scenario = tmp_path / "deep.toml"
    scenario.write_text(one_run(UR5).replace('name = "ur5"', 'urdf = "deep.urdf"'))
    line = one_line(["run", str(scenario), "--out", str(tmp_path / "out")])
    assert "robot.urdf" in line and "nest deeper than 64 levels" in line


@pytest.mark.parametrize("what", ["scenario", "urdf", "csv"])
def test_a_fifo_is_refused_not_waited_on(tmp_path, what):
    fifo = tmp_path / f"fifo.{what}"
    os.mkfifo(fifo)
    if what == "scenario":
        scenario = fifo
    else:
        scenario = tmp_path / "s.toml"
        text = one_run(UR5)
        if what == "urdf":
            text = text.replace('name = "ur5"', f'urdf = "{fifo.name}"')
        else:
            text = text.split("[path.waypoints]")[0] + f'[path.csv]\nfile = "{fifo.name}"\n\n[controller]' + text.split("[controller]")[1]
        scenario.write_text(text)
    line = one_line(["run", str(scenario), "--out", str(tmp_path / "out")], timeout=20)
    assert str(fifo) in line and "is not a regular file" in line


def test_a_fifo_is_refused_by_the_python_readers(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    message = typed(f"expect(ts.ConfigError, 'source', lambda: ts.ros.read_joint_trajectory({str(fifo)!r}))", timeout=20)
    assert "is not a regular file" in message


def test_huge_cartesian_sample_counts_name_the_key_and_bound(tmp_path):
    scenario = tmp_path / "s.toml"
    text = (SCENARIOS / "panda_circle.toml").read_text().replace("[path.cartesian]", "[path.cartesian]\nsamples = 1000000000000", 1)
    scenario.write_text(text)
    line = one_line(["run", str(scenario), "--out", str(tmp_path / "out")])
    assert "path.cartesian.samples: must be <= 1000000" in line


def test_huge_circle_and_cell_counts_are_config_errors():
    assert "at most 1000000" in typed("expect(ts.ConfigError, 'circle.samples', lambda: ts.robots.circle([0, 0, 0], 0.1, [0, 0, 1], 1.0, samples=10**12))")
    caps = textwrap.dedent("""
        path = ts.Quintic(np.zeros(2), np.array([1.0, -0.5]), 4.0)
        sc = ts.TimeScaler(4.0, 0.05, ts.Hyperbolic(5.0, 0.5, 1.5), rate_accel=2.0, rate_jerk=20.0)
        tr = ts.TrackingScaler(path, sc, ts.JointError(0.1))
    """)
    assert "at most 1000000" in typed(caps + "expect(ts.ConfigError, 'cells', lambda: tr.set_caps(joint_velocity=[0.6, 0.6], cells=10**12))")
    # a tool map of no coordinates was a Rust panic (PanicException)
    assert "1 to 1024" in typed(caps + "expect(ts.ConfigError, 'tool_dim', lambda: tr.set_caps(tool_speed=1.0, tool_map=lambda q: [], tool_dim=0))")


def test_substeps_are_bounded_and_count_against_the_run(tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text(one_run(UR5) + "\n[sim]\nsubsteps = 1000000000\n")
    assert "sim.substeps: must be <= 1000" in one_line(["run", str(scenario), "--out", str(tmp_path / "o")])
    scenario.write_text(one_run(UR5) + "\n[sim]\nsubsteps = 1000\nmax_time = 5000.0\n")
    line = one_line(["run", str(scenario), "--out", str(tmp_path / "o")])
    assert "sim.substeps" in line and "plant steps" in line


BOMB = "\n".join(
    ["a: &a [1,1,1,1,1,1,1,1,1]"]
    + [f"{n}: &{n} [" + ",".join([f"*{'abcdefgh'[k]}"] * 9) + "]" for k, n in enumerate("bcdefgh")]
    + ["joint_names: [a,b,c,d,e,f,g,h,i]", "points:", "- {positions: *h, time_from_start: {sec: 0, nanosec: 0}}", "- {positions: *h, time_from_start: {sec: 1, nanosec: 0}}"]
)


def test_a_yaml_alias_bomb_is_refused_with_a_short_message(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB)
    assert path.stat().st_size < 1000
    message = typed(f"expect(ts.ConfigError, 'yaml', lambda: ts.ros.read_joint_trajectory({str(path)!r}))", timeout=30)
    assert "expands to more than" in message and len(message) < 400


def test_deep_yaml_is_refused(tmp_path):
    path = tmp_path / "deep.yaml"
    path.write_text("joint_names: [j]\npoints: " + "[" * 100_000 + "]" * 100_000 + "\n")
    assert "nest deeper than 64" in typed(f"expect(ts.ConfigError, 'yaml', lambda: ts.ros.read_joint_trajectory({str(path)!r}))", timeout=30)


def two_points(first: str = "0", second: str = "1", sec: str = "1") -> str:
    return f"joint_names: [j]\npoints:\n- positions: [{first}]\n  time_from_start: {{sec: 0, nanosec: 0}}\n- positions: [{second}]\n  time_from_start: {{sec: {sec}, nanosec: 0}}\n"


def test_duplicate_yaml_keys_are_refused_naming_the_key_and_line():
    with pytest.raises(ts.ConfigError, match=r"found duplicate key 'joint_names'.*line 2") as info:
        ts.ros.read_joint_trajectory("joint_names: [j]\njoint_names: [k]\n" + two_points().split("\n", 1)[1])
    assert info.value.field == "yaml"


@pytest.mark.parametrize(
    "text, error, field",
    [
        (two_points(sec="1" + "0" * 400), ts.ConfigError, "points[1].time_from_start"),
        (two_points(first="1" + "0" * 400), ts.NonFiniteError, "points[0].positions[0]"),
        (two_points(sec="4294967296"), ts.ConfigError, "points[1].time_from_start"),
    ],
)
def test_out_of_range_yaml_numbers_are_typed_errors(text, error, field):
    # these were bare OverflowErrors
    with pytest.raises(error) as info:
        ts.ros.read_joint_trajectory(text)
    assert info.value.field == field and len(str(info.value)) < 300


def test_yaml_that_is_not_utf8_is_a_config_error(tmp_path):
    path = tmp_path / "latin.yaml"
    path.write_bytes(b"joint_names: [caf\xe9]\n")
    with pytest.raises(ts.ConfigError, match=r"latin.yaml: is not UTF-8 text \(byte 17\)"):
        ts.ros.read_joint_trajectory(path)


def test_a_binary_stream_is_a_config_error():
    import io

    with pytest.raises(ts.ConfigError, match="not a text stream"):
        ts.ros.read_joint_trajectory(io.BytesIO(two_points().encode()))


def test_a_csv_with_a_byte_order_mark_and_crlf_keeps_its_first_row(tmp_path):
    rows = ["-1.57, 1.57, -1.57, -1.57, 0.0, 0.0", "-1.20, 1.60, -1.97, -1.57, 0.5, 0.0", "-1.00, 1.70, -2.27, -1.57, 0.5, 0.0"]
    (tmp_path / "bom.csv").write_bytes(("\ufeff" + "".join(f"{t},{r}\r\n" for t, r in zip([0, 1, 2], rows))).encode())
    text = one_run(UR5)
    text = text.split("[path.waypoints]")[0] + '[path.csv]\nfile = "bom.csv"\n\n[controller]' + text.split("[controller]")[1]
    (tmp_path / "s.toml").write_text(text)
    loaded = ts.scenario.load(tmp_path / "s.toml")
    (result,) = loaded.evaluate("none", [{}], None, 1)
    # three rows at t = 0, 1, 2 s: a 2 s path (1 s when the first row was read as a header)
    assert result["travel_time"] == pytest.approx(2.0, abs=2e-3)
