"""``trajscale tune``: it beats the paper's settings, robust settings hold at every grid point
(checked by simulating them again), an interrupted study resumes, and bad specs are named."""

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest

from trajscale import scenario, tune
from trajscale.backends import Backend
from trajscale.results import read_table

SCRIPT = Path(sys.executable).with_name("trajscale")
SPACE = ["e1=0.1:2", "e2=2:20", "t_check=0.01:0.5:log", "slowdown=0.5:0.95", "speedup=1.01:1.5"]
PAPER = scenario.builtin("paper_sim2")
SMALL_GRID = tune.unknowns_grid(PAPER, payloads=(0.0, 0.5), frictions=(0.0, 1.5), limit_scales=(1.0, 0.8))


def study_of(out):
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    return optuna.load_study(study_name=tune.STUDY_NAME, storage=JournalStorage(JournalFileBackend(str(out / "study.journal"))))


def tuned(out):
    """paper_sim2 with its [scaler] table replaced by the written scaler.toml, as a user would."""
    source = Path(PAPER.source)
    text = re.sub(r"^\[scaler(?:\.[a-z_]+)?\]\n(?:[^\[\n].*\n|\n)*", "", source.read_text(), flags=re.M)
    assert "t_check" not in text
    return scenario.Scenario.parse(text + (out / "scaler.toml").read_text(), "tuned.toml", str(source.parent))


def test_a_small_tune_beats_the_papers_settings_at_no_larger_error(tmp_path):
    (paper,) = PAPER.evaluate("scaled", [{}])
    bound = paper["max_error_2nd_half"]
    report = tune.run("paper_sim2", tune.parse_space(SPACE), tmp_path, trials=40, constraints=[tune.parse_constraint(f"max_error_2nd_half<={bound}")], progress=False, echo=False)
    assert report["trials"] == 40 and not report["interrupted"]
    # the written [scaler] table, simulated again from a scenario that uses it
    (again,) = tuned(tmp_path).evaluate("scaled", [{}])
    assert again["finished"]
    assert again["travel_time"] < paper["travel_time"] - 0.5
    assert again["max_error_2nd_half"] <= bound
    assert again["travel_time"] == pytest.approx(report["chosen"]["travel_time"], abs=1e-12)
    # the front is what no trial beats in both objectives (brute force over trials.parquet)
    trials = [r for r in read_table(tmp_path / "trials.parquet") if r["feasible"]]
    front = {r["trial"] for r in read_table(tmp_path / "pareto.parquet")}
    beaten = lambda r: any(o["travel_time"] <= r["travel_time"] and o["max_error_2nd_half"] <= r["max_error_2nd_half"] and (o["travel_time"], o["max_error_2nd_half"]) != (r["travel_time"], r["max_error_2nd_half"]) for o in trials)
    assert front == {r["trial"] for r in trials if not beaten(r)}
    assert min(r["travel_time"] for r in trials) == report["chosen"]["travel_time"]
    assert (tmp_path / "pareto.png").stat().st_size > 10_000 and (tmp_path / "pareto.csv").is_file()


def test_robust_settings_meet_the_constraint_at_every_grid_point(tmp_path):
    constraint = tune.parse_constraint("max_error_2nd_half<=8")
    report = tune.run("paper_sim2", tune.parse_space(SPACE), tmp_path, trials=30, constraints=[constraint], robust=True, unknowns=SMALL_GRID, progress=False, echo=False)
    points = SMALL_GRID
    summaries = tuned(tmp_path).evaluate("scaled", points)
    assert all(s["finished"] and s["max_error_2nd_half"] <= 8 for s in summaries)
    # the check run is those simulations; its worst case is the chosen trial's score
    check = read_table(tmp_path / "check.parquet")
    assert [r["max_error_2nd_half"] for r in check] == [s["max_error_2nd_half"] for s in summaries]
    assert report["check"]["meets_constraints"]
    assert report["chosen"]["max_error_2nd_half"] == max(s["max_error_2nd_half"] for s in summaries)
    assert report["chosen"]["travel_time"] == max(s["travel_time"] for s in summaries)
    # the paper's settings do not hold over this grid: robustness had to be searched for
    paper = PAPER.evaluate("scaled", points)
    assert max(s["max_error_2nd_half"] for s in paper) > 8
    # one row per simulation, every setting and every metric
    rows = read_table(tmp_path / "simulations.parquet")
    assert len(rows) == 30 * len(points)
    assert {"trial", "point", "payload", "friction", "limit_scale", "scaler.policy.e1", "scaler.t_check", "plant.friction.viscous_1", "robot.name", "travel_time", "max_error_2nd_half", "max_torque_0"} <= set(rows[0])
    assert {r["scaler.policy.e1"] for r in rows if r["trial"] == 0} == {study_of(tmp_path).trials[0].params["e1"]}


def test_worst_case_score_is_the_max_over_points_and_constraints_use_it():
    problem = tune.Problem(PAPER, "scaled", {}, "rms_error", [tune.parse_constraint("max_error<=5"), tune.parse_constraint("path_length>=0.6")])
    metrics = dict.fromkeys(tune.METRICS, 0.0)
    summaries = [{**metrics, "travel_time": 3, "rms_error": 1, "max_error": 4, "path_length": 0.7, "finished": True}, {**metrics, "travel_time": 2, "rms_error": 2, "max_error": 6, "path_length": 0.5, "finished": False}]
    score = problem.score(summaries)
    assert score["values"] == [3, 2]
    assert score["constraints"] == {"max_error<=5": 1.0, "path_length>=0.6": pytest.approx(0.1), "unfinished": 1.0}


def test_invalid_combinations_fail_their_trial_and_count_against_the_budget(tmp_path):
    # e1 must stay below e2: here about half the trials break that rule
    report = tune.run("paper_sim2", tune.parse_space(["e1=0.1:10", "e2=0.5:12"]), tmp_path, trials=12, progress=False, echo=False)
    study = study_of(tmp_path)
    failed = [t for t in study.trials if t.state == optuna.trial.TrialState.FAIL]
    assert failed and all(t.params["e1"] >= t.params["e2"] and "scaler.policy.e2" in t.user_attrs["invalid"] for t in failed)
    assert report["trials"] == 12 == len(study.trials)


def test_a_killed_run_s_trials_in_flight_are_run_again(tmp_path):
    problem = tune.Problem(PAPER, "scaled", tune.parse_space(["e1=0.1:2"]))
    study = tune.open_study(problem, tmp_path / "study.journal", seed=0)
    lost = study.ask({"e1": problem.space["e1"].distribution()})  # as if the process died here
    resumed = tune.open_study(problem, tmp_path / "study.journal", seed=0)
    assert resumed.trials[lost.number].state == optuna.trial.TrialState.FAIL
    assert tune.run_trials(resumed, problem, 3, Backend(), batch=1, progress=False)
    done = [t for t in resumed.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(done) == 3 and done[0].params == lost.params


def test_interrupted_tune_keeps_its_trials_and_resumes(tmp_path):
    args = [str(SCRIPT), "tune", "paper_sim2", *(f"--space={s}" for s in SPACE), "--robust", "--batch", "2", "--out", str(tmp_path), "--no-progress"]
    proc = subprocess.Popen([*args, "--trials", "100000"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and (not (tmp_path / "study.journal").exists() or len(tune.counted(study_of(tmp_path))) < 4):
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=90)
    finally:
        proc.kill()
    assert proc.returncode == tune.INTERRUPTED, err
    assert "interrupted" in out and "resume" in out
    kept = [(t.number, t.params, t.values) for t in study_of(tmp_path).trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(kept) >= 4
    assert json.loads((tmp_path / "tune.json").read_text())["trials"] == len(kept)
    total = len(kept) + 3
    rerun = subprocess.run([*args, "--trials", str(total)], capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    after = study_of(tmp_path).trials
    assert len(tune.counted(study_of(tmp_path))) == total
    assert [(t.number, t.params, t.values) for t in after[: len(kept)]] == kept


def test_resuming_another_problem_is_refused(tmp_path):
    tune.run("paper_sim2", tune.parse_space(["e1=0.1:2"]), tmp_path, trials=2, progress=False, echo=False)
    with pytest.raises(tune.SpecError, match="space differ"):
        tune.run("paper_sim2", tune.parse_space(["e1=0.1:3"]), tmp_path, trials=2, progress=False, echo=False)


@pytest.mark.parametrize("spec", ["e1", "e1=", "=1:2", "e1=a:b", "e1=2:1", "e1=0:inf", "t_check=0:0.5:log", "e1=0.1:2:cubic", "e2=3,3"])
def test_bad_space_specs_are_named(spec):
    with pytest.raises(tune.SpecError) as info:
        tune.parse_space([spec])
    assert info.value.field == spec and f"`{spec}`" in str(info.value)


@pytest.mark.parametrize(
    "spec, why",
    [("colour=1:2", "colour"), ("slowdown=0.5:1.5", "slowdown"), ("policy=semi_constant,fast", "policy"), ("mode=1:2", "mode"), ("t_check=-1:1", "t_check"), ("plant.payload.mass=-1:1", "mass")],
)
def test_ranges_the_scenario_rejects_are_named(spec, why):
    space = tune.parse_space([spec])
    with pytest.raises(tune.SpecError) as info:
        tune.check_space(PAPER, "scaled", space)
    assert info.value.field == spec and f"--space `{spec}`" in str(info.value) and why in str(info.value).split("`:", 1)[1]


def test_a_key_given_twice_is_named():
    with pytest.raises(tune.SpecError, match="given twice") as info:
        tune.parse_space(["e1=0.1:1", "e1=0.2:1"])
    assert info.value.field == "e1=0.2:1"


@pytest.mark.parametrize("spec", ["max_error<3", "speed<=3", "max_error<=abc", "max_error<=inf", "<=3"])
def test_bad_constraints_are_named(spec):
    with pytest.raises(tune.SpecError) as info:
        tune.parse_constraint(spec)
    assert info.value.field == spec and f"`{spec}`" in str(info.value)


def test_good_specs_parse():
    space = tune.parse_space(["t_check=0.01:0.5:log", "policy=semi_constant,hyperbolic", "rate_slew=none,2"])
    assert space["t_check"] == tune.Dimension("t_check", 0.01, 0.5, log=True)
    tune.check_space(PAPER, "scaled", space)
    assert space["policy"].choices == ("semi_constant", "hyperbolic") and space["rate_slew"].choices == (None, 2.0)
    assert tune.parse_constraint(" rms_error >= 1e-3 ") == tune.Constraint("rms_error", ">=", 1e-3)


def test_the_cli_names_a_bad_spec_and_exits_2(tmp_path):
    result = subprocess.run([str(SCRIPT), "tune", "paper_sim2", "--space", "e1=0.1:2", "--constraint", "max_error=<3", "--out", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "--constraint `max_error=<3`" in result.stderr
    result = subprocess.run([str(SCRIPT), "tune", "paper_sim2", "--space", "e9=1:2", "--out", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "--space `e9=1:2`" in result.stderr
    assert not (tmp_path / "study.journal").exists()


def test_cli_tune_writes_its_files(tmp_path):
    result = subprocess.run([str(SCRIPT), "tune", "paper_sim2", "--space", "e1=0.1:2", "--space", "slowdown=0.5:0.95", "--trials", "6", "--out", str(tmp_path / "out"), "--no-progress"], capture_output=True, text=True, timeout=120)
    tmp_path = tmp_path / "out"
    assert result.returncode == 0, result.stderr
    for name in ("study.journal", "simulations.parquet", "simulations.csv", "trials.parquet", "trials.csv", "pareto.parquet", "pareto.csv", "pareto.png", "check.parquet", "check.csv", "scaler.toml", "tune.json"):
        assert (tmp_path / name).is_file(), name
    assert "chosen" in result.stdout and "[scaler]" in (tmp_path / "scaler.toml").read_text()


def test_without_constraints_the_knee_of_the_front_is_chosen():
    front = [{"travel_time": t, "rms_error": e} for t, e in [(1.0, 10.0), (2.0, 2.0), (10.0, 1.0)]]
    assert tune.choose(front, "rms_error", constrained=False) == front[1]
    assert tune.choose(front, "rms_error", constrained=True) == front[0]
    assert tune.choose([], "rms_error", constrained=False) is None
