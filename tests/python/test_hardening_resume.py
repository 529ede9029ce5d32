"""Issue 18, sweeps and studies from the command line: whole-number settings take the
integer-valued floats that grids and spaces give (they were refused as "floating point `200.0`,
expected usize"); a resumed sweep or study is the same problem, the contents of the files its
scenario names included (an edited CSV path was mixed with the old results); Ctrl-C stops a
sweep at once and the same command resumes it."""

import itertools
import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import trajscale as ts
from trajscale import sweep

TRAJSCALE = str(Path(sys.executable).with_name("trajscale"))
pytest.importorskip("pyarrow")


def cli(*argv, timeout=120):
    return subprocess.run([TRAJSCALE, *map(str, argv)], capture_output=True, text=True, timeout=timeout)


def one_line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


def results(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]


# ---- whole numbers from grids and spaces -----------------------------------------------------


def test_a_sweep_grid_of_integer_valued_floats_sets_whole_number_settings(tmp_path):
    out = tmp_path / "s"
    run = cli("sweep", "paper_sim2", "--run", "nearest", "--grid", "scaler.nearest.samples=200.0,300", "--grid", "sim.substeps=2.0", "--out", out, "--no-progress")
    assert run.returncode == 0, run.stderr
    rows = {r["params"]["scaler.nearest.samples"]: r for r in results(out)}
    assert set(rows) == {200.0, 300}
    # The reference: the same runs with the integers written as integers.
    loaded = ts.scenario.builtin("paper_sim2")
    for samples in (200, 300):
        (expected,) = loaded.evaluate("nearest", [{"scaler.nearest.samples": samples, "sim.substeps": 2}], None, 1)
        assert rows[samples]["travel_time"] == expected["travel_time"]
        assert rows[samples]["max_error"] == expected["max_error"]
    # 200 grid points are not 300: the setting did reach the run.
    assert rows[200.0]["max_error"] != rows[300]["max_error"]


@pytest.mark.parametrize(
    "grid, key",
    [("scaler.nearest.samples=200.5", "scaler.nearest.samples"), ("sim.substeps=2.5", "sim.substeps"), ("plant.sensor.seed=-1.0", "plant.sensor.seed"), ("path.paper_circle.samples=1e300", "path.paper_circle.samples")],
)
def test_a_fractional_whole_number_setting_is_one_line_naming_the_key(tmp_path, grid, key):
    run = cli("sweep", "paper_sim2", "--run", "nearest", "--grid", grid, "--out", tmp_path / "s", "--no-progress")
    assert run.returncode == 2
    line = one_line(run.stderr)
    assert line.startswith(f"trajscale sweep: error: --grid {key}: {key}: must be") and "whole number" in line, line


def test_a_tune_space_of_whole_numbers_sets_them(tmp_path):
    pytest.importorskip("optuna")
    out = tmp_path / "t"
    run = cli("tune", "paper_sim2", "--run", "nearest", "--space", "scaler.nearest.samples=200:400:3", "--space", "sim.substeps=1:2:2", "--trials", 3, "--batch", 3, "--out", out, "--no-progress")
    assert run.returncode == 0, run.stderr
    import csv

    with open(out / "trials.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3
    loaded = ts.scenario.builtin("paper_sim2")
    for row in rows:
        samples, substeps = float(row["scaler.nearest.samples"]), float(row["sim.substeps"])
        assert samples in (200.0, 300.0, 400.0) and substeps in (1.0, 2.0)
        # The reference: the run with the integers written as integers.
        (expected,) = loaded.evaluate("nearest", [{"scaler.nearest.samples": int(samples), "sim.substeps": int(substeps)}], None, 1)
        assert float(row["max_error_2nd_half"]) == expected["max_error_2nd_half"], row


def trials(out: Path) -> list[dict]:
    import csv

    with open(out / "trials.csv") as f:
        return list(csv.DictReader(f))


def test_a_continuous_tune_range_over_a_whole_number_draws_integers_within_its_bounds(tmp_path):
    pytest.importorskip("optuna")
    out = tmp_path / "t"
    run = cli("tune", "paper_sim2", "--run", "nearest", "--space", "scaler.nearest.samples=200:400", "--space", "sim.substeps=1:3:log", "--trials", 6, "--batch", 6, "--out", out, "--no-progress")
    assert run.returncode == 0, run.stderr
    rows = trials(out)
    assert len(rows) == 6
    loaded = ts.scenario.builtin("paper_sim2")
    for row in rows:
        # written as integers (the CSV holds "250", not "250.0"), within the bounds given
        samples, substeps = int(row["scaler.nearest.samples"]), int(row["sim.substeps"])
        assert 200 <= samples <= 400 and 1 <= substeps <= 3, row
        # The reference: the run with these integers.
        (expected,) = loaded.evaluate("nearest", [{"scaler.nearest.samples": samples, "sim.substeps": substeps}], None, 1)
        assert float(row["max_error_2nd_half"]) == expected["max_error_2nd_half"], row
    # Drawn from the range, not from a few values: six trials of 201 integers hit more than two.
    assert len({r["scaler.nearest.samples"] for r in rows}) > 2
    # The chosen settings are pasted as integers too.
    assert re.search(r"^samples = \d+$", (out / "scaler.toml").read_text(), re.M)


def test_a_tune_range_of_n_whole_numbers_draws_them_a_step_apart(tmp_path):
    pytest.importorskip("optuna")
    import optuna

    out = tmp_path / "t"
    run = cli("tune", "paper_sim2", "--run", "nearest", "--space", "scaler.nearest.samples=200:400:3", "--trials", 3, "--batch", 3, "--out", out, "--no-progress")
    assert run.returncode == 0, run.stderr
    assert {int(r["scaler.nearest.samples"]) for r in trials(out)} <= {200, 300, 400}
    study = optuna.load_study(study_name="trajscale-tune", storage=optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(out / "study.journal"))))
    assert {t.distributions["scaler.nearest.samples"] for t in study.trials} == {optuna.distributions.IntDistribution(200, 400, step=100)}


@pytest.mark.parametrize(
    "space, message",
    [
        ("scaler.nearest.samples=200.5:400", "--space `scaler.nearest.samples=200.5:400`: scaler.nearest.samples: must be a whole number >= 0 (at most 2^53), got 200.5"),
        ("sim.substeps=1:4:3", '--space `sim.substeps=1:4:3`: sim.substeps: must be "auto" or a whole number >= 1, got 2.5'),
    ],
)
def test_a_tune_range_over_a_whole_number_with_a_fraction_is_one_line_naming_the_key(tmp_path, space, message):
    pytest.importorskip("optuna")
    run = cli("tune", "paper_sim2", "--run", "nearest", "--space", space, "--trials", 3, "--out", tmp_path / "t", "--no-progress")
    assert run.returncode == 2
    assert one_line(run.stderr) == f"trajscale tune: error: {message}"


# ---- the resume key covers the files a scenario names ------------------------------------------

CSV_SCENARIO = """
name = "csv_sweep"
[robot]
name = "positioning_tool"
[path.csv]
file = "path.csv"
[error]
space = "joint"
unit = "deg"
[scaler]
t_check = 0.05
[scaler.policy]
kind = "semi_constant"
e1 = 0.5
e2 = 2.0
[[runs]]
name = "scaled"
timing = "error"
"""


def csv_rows(end: float) -> str:
    return "".join(f"{t}, {0.3 * t / 2 * end}, {-0.2 * t / 2 * end}\n" for t in (0.0, 0.5, 1.0, 1.5, 2.0))


def ur5_scenario(tmp_path: Path) -> str:
    """The shipped UR5 pick-and-place with its robot read from ``a.urdf`` beside it (a copy of
    the shipped URDF); returns the URDF's text."""
    text = (Path(ts.__file__).parent / "data" / "robots" / "ur5.urdf").read_text()
    (tmp_path / "a.urdf").write_text(text)
    scenario = (Path(ts.__file__).parent / "scenarios" / "ur5_pick_place.toml").read_text()
    scenario = scenario.replace('name = "ur5"                     # tool frame tool0 (robots.toml)', 'urdf = "a.urdf"\ntool_frame = "tool0"')
    assert 'urdf = "a.urdf"' in scenario
    (tmp_path / "s.toml").write_text(scenario)
    return text


def test_a_sweep_refuses_to_resume_after_its_csv_path_was_edited_and_resumes_once_restored(tmp_path):
    (tmp_path / "s.toml").write_text(CSV_SCENARIO)
    (tmp_path / "path.csv").write_text(csv_rows(1.0))
    out = tmp_path / "out"
    first = cli("sweep", tmp_path / "s.toml", "--grid", "t_check=0.05", "--out", out, "--no-progress")
    assert first.returncode == 0, first.stderr
    before = results(out)
    (tmp_path / "path.csv").write_text(csv_rows(2.0))  # the same settings, another path
    again = cli("sweep", tmp_path / "s.toml", "--grid", "t_check=0.05,0.1", "--out", out, "--no-progress")
    assert again.returncode == 2
    line = one_line(again.stderr)
    assert f"--out {out}: holds a sweep of another problem (the contents of path.csv.file changed since it ran)" in line, line
    assert results(out) == before  # refused: nothing added, nothing lost
    (tmp_path / "path.csv").write_text(csv_rows(1.0))
    resumed = cli("sweep", tmp_path / "s.toml", "--grid", "t_check=0.05,0.1", "--out", out, "--no-progress")
    assert resumed.returncode == 0, resumed.stderr
    assert results(out)[:1] == before and len(results(out)) == 2


def test_a_study_refuses_to_resume_after_its_urdf_was_edited(tmp_path):
    pytest.importorskip("optuna")
    text = ur5_scenario(tmp_path)
    out = tmp_path / "t"
    def tune(trials):
        return cli("tune", tmp_path / "s.toml", "--run", "semi_constant", "--space", "t_check=0.02:0.2", "--trials", trials, "--batch", 1, "--out", out, "--no-progress")

    first = tune(1)
    assert first.returncode == 0, first.stderr
    (tmp_path / "a.urdf").write_text(text.replace("<robot ", "<!-- edited -->\n<robot ", 1))
    again = tune(2)
    assert again.returncode == 2
    assert "holds a study of another problem (the contents of robot.urdf changed since it ran)" in one_line(again.stderr)


def test_a_sweep_refuses_to_resume_after_a_urdf_its_grid_names_was_edited(tmp_path):
    text = ur5_scenario(tmp_path)
    (tmp_path / "b.urdf").write_text(text)
    out = tmp_path / "out"

    def sweep_urdfs(*urdfs):
        return cli("sweep", tmp_path / "s.toml", "--run", "semi_constant", "--grid", f"robot.urdf={','.join(urdfs)}", "--out", out, "--no-progress")

    first = sweep_urdfs("a.urdf", "b.urdf")
    assert first.returncode == 0, first.stderr
    before = results(out)
    # The same robot, the file's bytes changed: a comment is enough to refuse.
    (tmp_path / "b.urdf").write_text(text.replace("<robot ", "<!-- edited -->\n<robot ", 1))
    again = sweep_urdfs("a.urdf", "b.urdf")
    assert again.returncode == 2
    line = one_line(again.stderr)
    assert line == f"trajscale sweep: error: --out {out}: holds a sweep of another problem (the contents of robot.urdf=b.urdf changed since it ran); use another --out", line
    assert results(out) == before  # refused: nothing added, nothing lost
    (tmp_path / "b.urdf").write_text(text)
    # Restored, the grid may grow: a third file is recorded, and then checked too.
    (tmp_path / "c.urdf").write_text(text)
    grown = sweep_urdfs("a.urdf", "b.urdf", "c.urdf")
    assert grown.returncode == 0, grown.stderr
    assert results(out)[:2] == before and len(results(out)) == 3
    (tmp_path / "c.urdf").write_text(text + "\n")
    assert "robot.urdf=c.urdf changed" in one_line(sweep_urdfs("a.urdf", "c.urdf").stderr)
    # The grid's own first file is the scenario's: edited, it is named by the scenario's key.
    (tmp_path / "c.urdf").write_text(text)
    (tmp_path / "a.urdf").write_text(text + "\n")
    assert "(the contents of robot.urdf changed since it ran)" in one_line(sweep_urdfs("a.urdf", "b.urdf").stderr)


def test_a_sweep_refuses_to_resume_after_a_csv_path_its_grid_names_was_edited(tmp_path):
    (tmp_path / "s.toml").write_text(CSV_SCENARIO)
    (tmp_path / "path.csv").write_text(csv_rows(1.0))
    (tmp_path / "b.csv").write_text(csv_rows(1.5))
    out = tmp_path / "out"
    argv = ["sweep", tmp_path / "s.toml", "--grid", "t_check=0.05", "--grid", "path.csv.file=path.csv,b.csv", "--out", out, "--no-progress"]
    assert cli(*argv).returncode == 0
    (tmp_path / "b.csv").write_text(csv_rows(2.0))
    again = cli(*argv)
    assert again.returncode == 2
    assert "(the contents of path.csv.file=b.csv changed since it ran)" in one_line(again.stderr)


def test_a_study_refuses_to_resume_after_a_file_its_space_names_was_edited(tmp_path):
    pytest.importorskip("optuna")
    (tmp_path / "s.toml").write_text(CSV_SCENARIO)
    (tmp_path / "path.csv").write_text(csv_rows(1.0))
    (tmp_path / "b.csv").write_text(csv_rows(1.5))
    out = tmp_path / "t"

    def tune(trials):
        return cli("tune", tmp_path / "s.toml", "--space", "path.csv.file=path.csv,b.csv", "--space", "t_check=0.02:0.2", "--trials", trials, "--batch", 2, "--out", out, "--no-progress")

    first = tune(2)
    assert first.returncode == 0, first.stderr
    (tmp_path / "b.csv").write_text(csv_rows(2.0))
    again = tune(4)
    assert again.returncode == 2
    line = one_line(again.stderr)
    assert line == f"trajscale tune: error: --out `{out}`: holds a study of another problem (the contents of path.csv.file=b.csv changed since it ran); use another --out", line
    (tmp_path / "b.csv").write_text(csv_rows(1.5))
    assert tune(4).returncode == 0


def test_a_sweep_folder_recorded_before_files_were_resumes_when_its_scenario_names_none(tmp_path):
    out = tmp_path / "s"
    sweep.run("paper_sim2", {"t_check": [0.05]}, out, threads=1, progress=False, echo=False)
    problem = json.loads((out / "problem.json").read_text())
    assert problem.pop("files") == {}
    (out / "problem.json").write_text(json.dumps(problem))
    assert len(sweep.run("paper_sim2", {"t_check": [0.05, 0.1]}, out, threads=1, progress=False, echo=False)) == 2


def test_an_unreadable_named_file_is_part_of_the_key_not_a_crash(tmp_path):
    (tmp_path / "s.toml").write_text(CSV_SCENARIO)
    loaded = ts.scenario.load(tmp_path / "s.toml")
    assert ts.files.inputs(loaded, "scaled") == {"path.csv.file": "unreadable (cannot be read: no such file or directory)"}
    (tmp_path / "path.csv").write_text(csv_rows(1.0))
    import hashlib

    assert ts.files.inputs(loaded, "scaled") == {"path.csv.file": hashlib.sha256(csv_rows(1.0).encode()).hexdigest()}


# ---- Ctrl-C ----------------------------------------------------------------------------------


def test_ctrl_c_stops_a_large_sweep_at_once_and_the_same_command_resumes_it(tmp_path):
    out = tmp_path / "s"
    argv = [TRAJSCALE, "sweep", "paper_sim2", "--grid", "t_check=0.02:0.2:40", "--grid", "e1=0.1:0.5:40", "--threads", "1", "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        # wait until a first chunk of results is written
        while not ((out / "results.jsonl").is_file() and (out / "results.jsonl").stat().st_size) and time.monotonic() < deadline:
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        sent = time.monotonic()
        try:
            _, stderr = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            pytest.fail("sweep still running 30 s after Ctrl-C")
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert one_line(stderr) == "trajscale sweep: interrupted"
    # Within a second on an idle core; 5 s leaves room for a loaded 2-core machine, while a sweep
    # that ignored the signal would go on for a minute.
    assert took < 5.0, took
    done = results(out)
    grid = sweep.parse_grid(["t_check=0.02:0.2:40", "e1=0.1:0.5:40"])
    # What was written is whole: the first grid points, in order, each once.
    assert 0 < len(done) < sweep.size(grid)
    assert [r["params"] for r in done] == list(itertools.islice(sweep.combinations(grid), len(done)))
    # A rerun into the same folder adds only the points not done: here the first 50 of the grid.
    first = dict(grid, e1=grid["e1"][:25], t_check=grid["t_check"][:2])
    again = sweep.run("paper_sim2", first, out, threads=1, progress=False, echo=False)
    assert results(out)[: len(done)] == done
    keys = [json.dumps(r["params"], sort_keys=True) for r in again]
    assert len(set(keys)) == len(keys) == len(done) + sum(1 for p in sweep.combinations(first) if p not in [r["params"] for r in done])
    # The reference for a resumed point: the same run on its own.
    (row,) = ts.scenario.builtin("paper_sim2").evaluate("scaled", [again[-1]["params"]], None, 1)
    assert again[-1]["max_error"] == row["max_error"]
