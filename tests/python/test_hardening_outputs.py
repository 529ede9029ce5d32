"""Issue 18, resumable outputs that stay correct and runs that stop: a cut journal repaired before
the next append (it made the study unreadable for good), one process per output folder (a
second tune was not refused), a sweep refusing to mix an edited scenario's results with the old
ones (it reported them side by side), an unreachable Ray address failing in seconds (it retried
for minutes), Ctrl-C stopping a huge tune batch at once with no trial left running."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import trajscale as ts
from trajscale import journal, locks, sweep, tune
from trajscale.output import OutputError

SCENARIOS = Path(ts.__file__).parent / "scenarios"
TRAJSCALE = str(Path(sys.executable).with_name("trajscale"))


def test_repair_drops_only_a_cut_last_record(tmp_path):
    path = tmp_path / "j.jsonl"
    records = [{"a": i, "text": "x" * i} for i in range(5)]
    whole = "".join(json.dumps(r) + "\n" for r in records)
    for cut in range(len(whole) + 1):
        path.write_text(whole[:cut])
        journal.repair(path)
        kept = [json.loads(line) for line in path.read_text().splitlines()]
        # every record written in full before the cut is kept, nothing else
        assert kept == [r for r, end in zip(records, itertools_accumulate(whole)) if end <= cut]
    assert journal.repair(tmp_path / "missing") == 0


def itertools_accumulate(text: str) -> list[int]:
    """The offset just past each line of ``text``."""
    ends, at = [], 0
    for line in text.splitlines(keepends=True):
        at += len(line)
        ends.append(at)
    return ends


def small_tune(out: Path, trials: int = 2, **kw):
    space = tune.parse_space(["t_check=0.02:0.2"])
    return tune.run("paper_sim2", space, out, trials=trials, batch=2, progress=False, echo=False, **kw)


def test_a_tune_journal_with_a_cut_last_line_resumes_and_stays_readable(tmp_path):
    out = tmp_path / "t"
    small_tune(out)
    study = out / "study.journal"
    data = study.read_bytes()
    study.write_bytes(data + data.splitlines(keepends=True)[-1][:25])  # kill -9 mid-write
    report = small_tune(out, trials=4)
    assert report["trials"] == 4
    # a third run reads the journal the second appended to
    assert small_tune(out, trials=4)["trials"] == 4
    assert not list(out.glob("*.lock")) and not list(tmp_path.glob(".t*"))


def test_a_damaged_tune_journal_is_a_one_line_error(tmp_path):
    out = tmp_path / "t"
    small_tune(out)
    study = out / "study.journal"
    study.write_bytes(b"\xff\xfe not json\n" + study.read_bytes())
    with pytest.raises(ts.ScenarioError, match="is not a readable study journal"):
        small_tune(out, trials=3)


def hold_lock(folder: Path) -> subprocess.Popen:
    """A child that holds ``folder``'s lock until killed."""
    code = f"import time; from trajscale.locks import folder_lock\nwith folder_lock({str(folder)!r}, 'tune'):\n    print('HELD', flush=True); time.sleep(60)"
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "HELD"
    return child


def test_one_process_per_output_folder_and_a_killed_one_leaves_it_free(tmp_path):
    out = tmp_path / "t"
    small_tune(out)
    child = hold_lock(out)
    try:
        with pytest.raises(OutputError, match=rf"is in use by trajscale tune \(pid {child.pid}\)"):
            small_tune(out, trials=3)
        with pytest.raises(OutputError, match="is in use"):
            sweep.run("paper_sim2", {"t_check": [0.05]}, out, progress=False, echo=False, force=True)
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait()
    assert small_tune(out, trials=3)["trials"] == 3


def test_a_sweep_refuses_to_mix_an_edited_scenarios_results(tmp_path):
    scenario = tmp_path / "s.toml"
    text = (SCENARIOS / "paper_sim2.toml").read_text()
    scenario.write_text(text)
    out = tmp_path / "sweep"
    assert len(sweep.run(scenario, {"t_check": [0.05]}, out, progress=False, echo=False)) == 1
    scenario.write_text(text + "\n[plant.payload]\nmass = 3.0\n")
    with pytest.raises(sweep.SweepError, match=r"holds a sweep of another problem \(settings \(plant\) differ"):
        sweep.run(scenario, {"t_check": [0.05, 0.1]}, out, progress=False, echo=False)
    scenario.write_text(text)
    assert len(sweep.run(scenario, {"t_check": [0.05, 0.1]}, out, progress=False, echo=False)) == 2


def test_an_unreachable_ray_address_fails_at_once_in_one_line(tmp_path):
    pytest.importorskip("ray")
    result = subprocess.run(
        [TRAJSCALE, "sweep", "paper_sim2", "--grid", "t_check=0.05", "--ray", "127.0.0.1:1", "--out", str(tmp_path / "s"), "--no-progress"],
        capture_output=True, text=True, timeout=30,
    )
    assert result.returncode == 2, result.stderr
    (line,) = result.stderr.strip().splitlines()
    assert "--ray 127.0.0.1:1: no Ray cluster answers there" in line


def test_ctrl_c_stops_a_huge_tune_batch_at_once_leaving_no_trial_running(tmp_path):
    out = tmp_path / "t"
    argv = [TRAJSCALE, "tune", "paper_sim2", "--space", "t_check=0.02:0.2", "--trials", "100000", "--batch", "100000", "--threads", "1", "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        journal_file = out / "study.journal"
        deadline = time.monotonic() + 60
        # wait until trials are being asked (each is a journal line) and simulated
        while not (journal_file.is_file() and journal_file.read_bytes().count(b"\n") > 30) and time.monotonic() < deadline:
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            pytest.fail("tune still running 20 s after Ctrl-C")
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == tune.INTERRUPTED
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    study = optuna.load_study(study_name=tune.STUDY_NAME, storage=JournalStorage(JournalFileBackend(str(journal_file))))
    states = {t.state for t in study.get_trials(deepcopy=False)}
    assert optuna.trial.TrialState.RUNNING not in states and optuna.trial.TrialState.WAITING not in states
