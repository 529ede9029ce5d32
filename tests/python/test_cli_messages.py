"""Messages, not tracebacks: a user's mistake ends with one line naming the file and what is
wrong, and a non-zero exit. Each case is the user's command and the line they need to see."""

import os
import sys
from pathlib import Path

import pytest

from test_cli_outputs import one_line_error, trajscale

GOOD = 'name = "mine"\n[robot]\nname = "positioning_tool"\n[path.paper_circle]\n[[runs]]\nname = "a"\ntiming = "error"\n'


def write(path: Path, data: bytes | str) -> Path:
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    return path


@pytest.mark.parametrize(
    "content, words",
    [
        (GOOD.encode() + b"# caf\xe9\n", "is not UTF-8 text"),
        ("name = 'x'\nruns = [", "is not valid TOML: line 2"),
        (GOOD + "plant.sensor.noise_std = inf\n", "runs[0].plant.sensor.noise_std: must be a finite number"),
        (GOOD + "colour = 1\n", "runs[0].colour: is not a known key"),
    ],
)
def test_a_bad_scenario_file_is_one_line_naming_it(tmp_path, content, words):
    path = write(tmp_path / "mine.toml", content)
    line = one_line_error(trajscale("run", str(path), "--out", str(tmp_path / "out")))
    assert f"{path}: " in line and words in line, line
    assert not (tmp_path / "out").exists()


def test_a_folder_given_as_the_scenario(tmp_path):
    line = one_line_error(trajscale("run", str(tmp_path), "--out", str(tmp_path / "out")))
    assert line.endswith(f"{tmp_path}: is a folder, not a scenario file")


def test_an_unknown_shipped_scenario(tmp_path):
    line = one_line_error(trajscale("run", "paper_sim9", "--out", str(tmp_path / "out")))
    assert "paper_sim9: is neither a file nor a shipped scenario" in line


def test_a_file_where_a_folder_is_needed(tmp_path):
    write(tmp_path / "file", "x")
    line = one_line_error(trajscale("run", "paper_sim1", "--out", str(tmp_path / "file" / "out")))
    assert f"{tmp_path / 'file'}: is a file, not a folder" in line


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_permission_denied(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    line = one_line_error(trajscale("run", "paper_sim1", "--out", str(locked / "out")))
    assert "permission denied" in line


def test_a_corrupt_line_in_a_sweeps_results_on_resume(tmp_path):
    out = tmp_path / "sweep"
    assert trajscale("sweep", "paper_sim2", "--grid", "t_check=0.05", "--out", str(out), "--no-progress").returncode == 0
    results = out / "results.jsonl"
    results.write_text("this is not json\n" + results.read_text())
    line = one_line_error(trajscale("sweep", "paper_sim2", "--grid", "t_check=0.05,0.1", "--out", str(out), "--no-progress"), "sweep")
    assert f"{results}: line 1: is not a sweep result" in line


def test_a_run_name_that_is_not_in_the_scenario(tmp_path):
    line = one_line_error(trajscale("sweep", "paper_sim2", "--grid", "t_check=0.05", "--run", "fast", "--out", str(tmp_path / "s")), "sweep")
    assert 'has no run "fast"' in line
    assert not (tmp_path / "s").exists()


def test_a_reader_that_closes_the_pipe_ends_the_command_quietly():
    """`trajscale robots | head`: the reader goes away before the output is written. The command stops as a Unix
    tool does (status 128 + SIGPIPE), with nothing on stderr; before, it said `error: broken pipe`."""
    import subprocess

    from test_cli_outputs import SCRIPT

    read, write = os.pipe()
    os.close(read)  # the reader is gone before the first byte
    try:
        result = subprocess.run([str(SCRIPT), "robots"], stdout=write, stderr=subprocess.PIPE, text=True, timeout=300)
    finally:
        os.close(write)
    assert result.returncode == 141, result
    assert result.stderr == ""
