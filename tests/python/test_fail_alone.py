"""Runs fail alone: in ``run``, ``compare``, ``sweep`` and ``tune`` a run or grid point that fails is
recorded with its error, the rest still runs and is written, the exit status is 1 with the count of
failures printed last, and ``--fail-fast`` stops at the first. Each command runs in a subprocess
with a timeout (a hang fails the test)."""

import csv
import json
import subprocess
import sys
from pathlib import Path

from trajscale import scenario

SCRIPT = Path(sys.executable).with_name("trajscale")
UR5 = Path(scenario.builtin("ur5_pick_place").source)
#: A diverging plant: explicit integration of this much viscous friction at 1 ms blows up.
DIVERGING = 1e7


def trajscale(*args, cwd=None):
    return subprocess.run([str(SCRIPT), *args], capture_output=True, text=True, timeout=300, cwd=cwd)


def stop_scenario(folder: Path) -> Path:
    """The UR5's pick-and-place plan with a stop at the pick (the waypoint repeated), and a
    ``toppra`` run whose torque limits (5 N·m) cannot even hold the arm against gravity there:
    toppra finds no solution."""
    text = UR5.read_text()
    text = text.replace("times = [0.0, 1.0, 1.6, 2.2, 3.6, 4.2, 4.8]", "times = [0.0, 1.0, 1.6, 2.0, 2.6, 4.0, 4.6, 5.2]")
    pick = "    [0.5, -1.00, 1.70, -2.27, -1.57, 0.5],\n"
    assert text.count(pick) == 1
    text = text.replace(pick, pick * 2)
    runs = text.index("[[runs]]")
    text = text[:runs] + '[[runs]]\nname = "none"\ntiming = "none"\n\n[[runs]]\nname = "toppra"\ntiming = "toppra"\ncontroller.torque_limits = [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]\n\n[[runs]]\nname = "semi_constant"\ntiming = "error"\n'
    path = folder / "stop.toml"
    path.write_text(text.replace('name = "ur5_pick_place"', 'name = "stop"'))
    return path


def test_run_writes_every_other_run_and_reports_the_failed_one(tmp_path):
    result = trajscale("run", str(stop_scenario(tmp_path)), "--out", str(tmp_path / "out"))
    assert result.returncode == 1, result.stderr
    out = tmp_path / "out"
    assert (out / "none.csv").is_file() and (out / "semi_constant.csv").is_file() and not (out / "toppra.csv").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["toppra"]["status"] == "failed" and "toppra found no solution" in summary["toppra"]["error"]
    assert summary["none"]["status"] == "ok" and summary["semi_constant"]["finished"]
    assert summary["semi_constant"]["stretched"]["status"] == "ok"
    assert "failed" in next(line for line in result.stdout.splitlines() if line.split()[1:2] == ["toppra"])
    last = result.stderr.strip().splitlines()[-1]
    assert last == "trajscale run: 1 of 4 runs failed"  # none, toppra, semi_constant and its stretched twin


def test_run_fail_fast_stops_at_the_first_failure(tmp_path):
    result = trajscale("run", str(stop_scenario(tmp_path)), "--out", str(tmp_path / "out"), "--fail-fast")
    assert result.returncode == 1
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert list(summary) == ["none", "toppra"]  # semi_constant, after the failure, did not run


def test_compare_records_a_failed_method_at_every_point_and_runs_the_rest(tmp_path):
    result = trajscale("compare", str(stop_scenario(tmp_path)), "--out", str(tmp_path / "out"), "--payload", "0,1", "--friction", "0", "--limit-scale", "1", "--no-progress")
    assert result.returncode == 1, result.stderr
    with open(tmp_path / "out" / "compare.csv") as f:
        rows = list(csv.DictReader(f))
    by = {}
    for r in rows:
        by.setdefault(r["run"], []).append(r)
    assert list(by) == ["none", "toppra", "semi_constant", "semi_constant/stretched"]
    assert all(r["status"] == "failed" and "toppra found no solution" in r["error"] and r["travel_time"] == "" for r in by["toppra"])
    assert all(r["status"] == "ok" and float(r["travel_time"]) > 0 for m in ("none", "semi_constant", "semi_constant/stretched") for r in by[m])
    assert result.stderr.strip().splitlines()[-1] == "trajscale compare: 2 of 8 runs failed"


def test_sweep_records_a_diverging_grid_point_and_completes_the_rest(tmp_path):
    out = tmp_path / "out"
    result = trajscale("sweep", "paper_sim2", "--grid", f"friction=0,{DIVERGING:g}", "--grid", "t_check=0.05,0.1", "--out", str(out), "--no-progress")
    assert result.returncode == 1, result.stderr
    results = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(results) == 4
    failed = [r for r in results if r["status"] == "failed"]
    assert [r["params"]["friction"] for r in failed] == [DIVERGING, DIVERGING] and all('run "scaled"' in r["error"] for r in failed)
    assert all(r["finished"] for r in results if r["status"] == "ok")
    with open(out / "results.csv") as f:
        assert sorted(r["status"] for r in csv.DictReader(f)) == ["failed", "failed", "ok", "ok"]
    assert (out / "pareto.csv").is_file()
    assert result.stderr.strip().splitlines()[-1] == "trajscale sweep: 2 of 4 grid points failed"


def test_sweep_fail_fast_stops_after_the_chunk_with_the_failure(tmp_path):
    out = tmp_path / "out"
    result = trajscale("sweep", "paper_sim2", "--grid", f"friction={DIVERGING:g},0", "--grid", "t_check=0.05,0.1", "--chunk", "1", "--threads", "1", "--out", str(out), "--no-progress", "--fail-fast")
    assert result.returncode == 1
    results = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert [r["status"] for r in results] == ["failed"]


def test_a_tune_whose_check_run_fails_exits_non_zero(tmp_path):
    out = tmp_path / "out"
    result = trajscale("tune", "paper_sim2", "--space", "e1=0.2:1", "--trials", "2", "--friction", f"0,{DIVERGING:g}", "--payload", "0", "--limit-scale", "1", "--out", str(out), "--no-progress")
    assert result.returncode == 1, result.stderr
    report = json.loads((out / "tune.json").read_text())
    assert report["chosen"] is not None and 'run "scaled"' in report["check"]["invalid"] and not report["check"]["meets_constraints"]
    with open(out / "check.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["status"] for r in rows] == ["ok", "failed"] and float(rows[1]["friction"]) == DIVERGING
    assert result.stderr.strip().splitlines()[-1] == "trajscale tune: 1 of 3 trials and check runs failed"


def test_a_tune_with_trials_the_core_rejects_counts_them_and_exits_non_zero(tmp_path):
    out = tmp_path / "out"
    # e1 must stay below e2: the trials that draw e1 >= e2 are rejected by the core
    result = trajscale("tune", "paper_sim2", "--space", "e1=0.1:15", "--space", "e2=5:20", "--trials", "8", "--out", str(out), "--no-progress")
    report = json.loads((out / "tune.json").read_text())
    assert report["failed"] and all(f["params"]["e1"] >= f["params"]["e2"] and "e2" in f["error"] for f in report["failed"])
    assert result.returncode == 1
    assert result.stderr.strip().splitlines()[-1] == f"trajscale tune: {len(report['failed'])} of 9 trials and check runs failed"
