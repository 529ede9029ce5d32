"""Nothing lost, nothing littered: what ``--out`` may replace, and what an interrupted or killed
command leaves behind. Each case is a user's command and the outcome they need."""

import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

SCRIPT = Path(sys.executable).with_name("trajscale")
# A compare long enough to be interrupted: 3 runs × 400 grid points of the paper's task.
LONG_COMPARE = ["compare", "paper_sim2", "--payload", ",".join(str(i / 100) for i in range(40)), "--friction", ",".join(str(i / 10) for i in range(10)), "--limit-scale", "1"]


def wait_for(proc, text):
    """Reads the command's stderr until ``text`` shows (its progress bar: the runs have started)."""
    seen = ""
    while text not in seen:
        char = proc.stderr.read(1)
        assert char, f"ended before {text!r}: {seen}"
        seen += char
    return seen


def trajscale(*args, cwd=None, env=None):
    return subprocess.run([str(SCRIPT), *args], capture_output=True, text=True, cwd=cwd, env=env, timeout=300)


def one_line_error(result, command="run"):
    assert result.returncode == 2, result
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"trajscale {command}: error: "), result.stderr
    assert "Traceback" not in result.stderr
    return lines[0]


def test_out_onto_an_existing_file_is_refused_and_the_file_kept(tmp_path):
    target = tmp_path / "notes.txt"
    target.write_text("mine")
    line = one_line_error(trajscale("run", "paper_sim1", "--out", str(target)))
    assert "exists and is not a folder" in line
    assert target.read_text() == "mine" and sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_a_folder_trajscale_did_not_write_is_replaced_only_with_force(tmp_path):
    folder = tmp_path / "results"
    folder.mkdir()
    (folder / "thesis.tex").write_text("mine")
    line = one_line_error(trajscale("run", "paper_sim1", "--out", str(folder)))
    assert "--force" in line and (folder / "thesis.tex").read_text() == "mine"
    assert trajscale("run", "paper_sim1", "--out", str(folder), "--force").returncode == 0
    assert not (folder / "thesis.tex").exists() and (folder / "scaled.csv").is_file()


def test_an_earlier_output_is_replaced(tmp_path):
    out = tmp_path / "out"
    assert trajscale("run", "paper_sim1", "--out", str(out)).returncode == 0
    (out / "stale.csv").write_text("old")
    assert trajscale("run", "paper_sim2", "--out", str(out)).returncode == 0
    assert (out / "nearest.csv").is_file() and not (out / "stale.csv").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


@pytest.mark.parametrize("out", [".", "", "/", ".."])
def test_dangerous_outs_are_refused_and_leave_nothing(tmp_path, out):
    work = tmp_path / "work"
    work.mkdir()
    line = one_line_error(trajscale("run", "paper_sim1", "--out", out, cwd=work))
    assert "--out" in line
    assert list(work.iterdir()) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["work"]


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_command_leaves_no_partial_folder(tmp_path, signum, status):
    proc = subprocess.Popen([str(SCRIPT), *LONG_COMPARE, "--out", str(tmp_path / "cmp")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for(proc, "compare:")
        time.sleep(0.5)
        assert proc.poll() is None, "the compare ended before it could be interrupted"
        proc.send_signal(signum)
        sent = time.perf_counter()
        _, err = proc.communicate(timeout=60)
        stopped_after = time.perf_counter() - sent
    finally:
        proc.kill()
    assert proc.returncode == status, err
    assert "interrupted" in err and "Traceback" not in err and "panicked" not in err, err
    # Within a second on an idle core (signals are looked at every 50 ms); 5 s leaves room for a
    # loaded 2-core machine, while a run that ignored the signal would go on for minutes.
    assert stopped_after < 5.0, stopped_after
    assert list(tmp_path.iterdir()) == []


def test_partial_folders_of_a_killed_command_are_removed_by_the_next(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True).stdout.strip()
    leftover = tmp_path / f".out.partial-{dead}-abc"
    leftover.mkdir()
    assert trajscale("run", "paper_sim1", "--out", str(tmp_path / "out")).returncode == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_outputs_get_the_users_umask(tmp_path):
    env = dict(os.environ)
    result = subprocess.run(f"umask 027 && exec {SCRIPT} run paper_sim1 --out {tmp_path / 'out'}", shell=True, capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    folder = stat.S_IMODE((tmp_path / "out").stat().st_mode)
    csv = stat.S_IMODE((tmp_path / "out" / "scaled.csv").stat().st_mode)
    assert folder == 0o750 and csv == 0o640, (oct(folder), oct(csv))
