"""The installed ``trajscale`` script: help, run, reproduce (files, determinism, atomicity)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from trajscale import reproduce

SCRIPT = Path(sys.executable).with_name("trajscale")
CSVS = ["sim1/none.csv", "sim1/scaled.csv", "sim1/scaled_initial_check.csv", "sim1/speed_aware.csv", "sim2/none.csv", "sim2/scaled.csv", "sim2/nearest.csv", "sim2/speed_aware.csv"]


def run(*args, check=True):
    return subprocess.run([str(SCRIPT), *args], capture_output=True, text=True, check=check)


def test_help_lists_the_subcommands():
    out = run("--help").stdout
    for command in ("reproduce", "run", "compare", "sweep", "robots"):
        assert command in out


def test_reproduce_writes_every_file_and_is_deterministic(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    out = run("reproduce", "--out", str(first)).stdout
    assert "nearest" in out and "travel" in out
    for name in CSVS + ["fig5.png", "fig6.png", "fig7.png", "fig8.png", "summary.json"]:
        assert (first / name).is_file(), name
    summary = json.loads((first / "summary.json").read_text())
    assert set(summary) == {"sim1", "sim2"} and set(summary["sim2"]) == {"none", "scaled", "nearest", "speed_aware"}
    assert summary["sim2"]["nearest"]["settings"]["scaler"]["t_check"] == 0.05
    reproduce.run(second, figures=False, echo=False)
    for name in CSVS:
        assert (first / name).read_bytes() == (second / name).read_bytes(), name


def test_a_failed_reproduce_leaves_the_old_results_untouched(tmp_path, monkeypatch):
    out = tmp_path / "paper"
    reproduce.run(out, figures=False, echo=False)
    (out / "marker").write_text("old")

    def broken(*args, **kwargs):
        raise RuntimeError("plotting failed")

    monkeypatch.setattr(reproduce, "_figures", broken)
    with pytest.raises(RuntimeError):
        reproduce.run(out, echo=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]  # nothing partial left
    assert (out / "marker").read_text() == "old"


def test_run_a_scenario_file(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('name = "mine"\n[robot]\nname = "positioning_tool"\n[path.paper_circle]\n[[runs]]\nname = "fast"\ntiming = "error"\nscaler = { t_check = 0.1, policy = { speedup = 1.5 } }\n')
    run("run", str(path), "--out", str(tmp_path / "out"))
    assert (tmp_path / "out" / "fast.csv").is_file()
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())["fast"]
    assert summary["finished"] is True and summary["timing"] == "error"
    assert summary["settings"]["scaler"]["policy"]["speedup"] == 1.5 and summary["settings"]["scaler"]["policy"]["e1"] == 0.5


def test_run_reports_a_missing_scenario_in_one_line(tmp_path):
    result = run("run", "/nonexistent.toml", "--out", str(tmp_path / "never"), check=False)
    assert result.returncode == 2
    assert result.stderr.strip() == "trajscale run: error: /nonexistent.toml: cannot be read: no such file"
    assert not (tmp_path / "never").exists()
