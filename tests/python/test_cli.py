"""The installed ``trajscale`` script: help, run, reproduce (files, determinism, atomicity)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from trajscale import reproduce

SCRIPT = Path(sys.executable).with_name("trajscale")
CSVS = ["sim1/none.csv", "sim1/scaled.csv", "sim1/scaled_initial_check.csv", "sim2/none.csv", "sim2/scaled.csv", "sim2/nearest.csv"]


def run(*args, check=True):
    return subprocess.run([str(SCRIPT), *args], capture_output=True, text=True, check=check)


def test_help_lists_the_subcommands():
    out = run("--help").stdout
    for command in ("reproduce", "run"):
        assert command in out


def test_reproduce_writes_every_file_and_is_deterministic(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    out = run("reproduce", "--out", str(first)).stdout
    assert "nearest" in out and "travel" in out
    for name in CSVS + ["fig5.png", "fig6.png", "fig7.png", "fig8.png", "summary.json"]:
        assert (first / name).is_file(), name
    summary = json.loads((first / "summary.json").read_text())
    assert set(summary) == {"sim1", "sim2"} and set(summary["sim2"]) == {"none", "scaled", "nearest"}
    reproduce.run(second, figures=False, echo=False)
    for name in CSVS:
        assert (first / name).read_bytes() == (second / name).read_bytes(), name


def test_a_failed_reproduce_leaves_the_old_results_untouched(tmp_path, monkeypatch):
    out = tmp_path / "paper"
    out.mkdir()
    (out / "marker").write_text("old")

    def broken(*args, **kwargs):
        raise RuntimeError("plotting failed")

    monkeypatch.setattr(reproduce, "_figures", broken)
    with pytest.raises(RuntimeError):
        reproduce.run(out, echo=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]
    assert (out / "marker").read_text() == "old"


def test_run_a_scenario_file(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('name = "mine"\n[[runs]]\nname = "fast"\ntiming = "error"\nt_check = 0.1\nspeedup = 1.5\n')
    run("run", str(path), "--out", str(tmp_path / "out"))
    assert (tmp_path / "out" / "fast.csv").is_file()
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["fast"]["finished"] is True


def test_run_reports_a_bad_scenario_with_its_key():
    result = run("run", "/nonexistent.toml", "--out", "/tmp/never", check=False)
    assert result.returncode == 2
    assert "`file`" in result.stderr
