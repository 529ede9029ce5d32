"""Issue 18, fuzzing the Python-side parsers: the JointTrajectory YAML reader (mutated echo
output and generated documents with aliases, deep nesting, odd scalars), the journals (cut at
every point, bytes flipped), the `--grid`/`--space` specs and a sweep folder's files. Each input
gives a result or a typed error (ConfigError, ShapeError, NonFiniteError, the tune's SpecError,
the sweep's SweepError) with a short one-line message: never another exception. Example counts
from the hypothesis profile (HYPOTHESIS_MAX_EXAMPLES), or FUZZ_CASES where given."""

import json
import math
import os
from pathlib import Path

import pytest

from hypothesis import given, settings
from hypothesis import strategies as st

import trajscale as ts
from trajscale import journal
from trajscale.output import OutputError

DATA = Path(__file__).parent / "data"
ECHO = (DATA / "ros2_echo_joint_trajectory.yaml").read_text()
TYPED = (ts.ConfigError, ts.ShapeError, ts.NonFiniteError)
TOKENS = ["&a ", "*a", "[", "]", "{", "}", ": ", "- ", "\n", "  ", "!!python/object:os.system ", "1e999", "-.inf", ".nan",
          "10" * 200, "~", "'", '"', "? ", "---\n", "...\n", "\t", "\ufeff", "&b [*a, *a, *a, *a]", "<<: *a\n"]


def read(text: str):
    try:
        trajectory = ts.ros.read_joint_trajectory(text if "\n" in text else text + "\n", index=0)
    except TYPED as err:
        message = str(err)
        assert len(message) < 600 and "\n" not in message, message
        return None
    assert trajectory.positions.shape == (len(trajectory.time_from_start), trajectory.dof)
    return trajectory


@given(st.lists(st.tuples(st.integers(0, len(ECHO)), st.integers(0, 40), st.sampled_from(TOKENS), st.integers(0, 2)), min_size=1, max_size=5))
def test_mutated_echo_output_reads_or_fails_typed(edits):
    text = ECHO
    for at, length, token, kind in edits:
        at = at % (len(text) + 1)
        text = {0: text[:at] + text[at + length :], 1: text[:at] + token + text[at:], 2: text[:at] + text[at : at + length] * 3 + text[at:]}[kind]
    read(text)


scalars = st.one_of(st.integers(-(10**400), 10**400), st.floats(allow_nan=True), st.text(max_size=5), st.booleans(), st.none())
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(["sec", "nanosec", "positions", "velocities", "points", "x"]), inner, max_size=4)), max_leaves=20)


@given(st.lists(st.dictionaries(st.sampled_from(["positions", "velocities", "accelerations", "time_from_start"]), values), max_size=4), st.lists(st.text(min_size=1, max_size=3), max_size=3))
def test_generated_messages_read_or_fail_typed(points, names):
    import yaml

    read(yaml.safe_dump({"joint_names": names, "points": points}, default_flow_style=True, width=10**6))


@given(st.integers(0, 10**6), st.lists(st.integers(11, 255), max_size=8), st.integers(0, 4))
def test_a_journal_cut_or_damaged_anywhere_keeps_its_whole_records(tmp_path_factory, cut, noise, where):
    path = tmp_path_factory.mktemp("j") / "results.jsonl"
    records = [{"params": {"t": i}, "travel_time": 1.0 + i} for i in range(6)]
    whole = "".join(json.dumps(r) + "\n" for r in records).encode()
    cut = cut % (len(whole) + 1)
    path.write_bytes(whole[:cut] + bytes(noise) * (where == 0))
    journal.repair(path)
    lines = path.read_bytes().splitlines()
    complete = whole[:cut].count(b"\n")
    assert [json.loads(line) for line in lines[:complete]] == records[:complete]
    assert len(lines) == complete  # the cut record and any bytes after it are gone
    assert path.read_bytes().endswith(b"\n") or not path.read_bytes()


@pytest.fixture(scope="module")
def tune_journal(tmp_path_factory):
    """A small study's journal and its problem."""
    from trajscale import tune

    out = tmp_path_factory.mktemp("tune") / "t"
    space = tune.parse_space(["t_check=0.02:0.2", "policy=semi_constant,hyperbolic"])
    tune.run("paper_sim2", space, out, trials=3, batch=3, progress=False, echo=False)
    problem = tune.Problem(ts.scenario.builtin("paper_sim2"), "scaled", space)
    assert len(tune.trial_rows(tune.open_study(problem, out / "study.journal"))) == 3  # the untampered one opens
    return (out / "study.journal").read_bytes(), problem


line_edits = st.tuples(st.integers(0, 10**6), st.sampled_from(["drop", "repeat", "cut", "garble", "swap"]), st.integers(0, 10**6))


@settings(max_examples=int(os.environ.get("FUZZ_CASES", "25")))
@given(st.lists(line_edits, min_size=1, max_size=3))
def test_a_tampered_tune_journal_opens_or_fails_typed(tmp_path_factory, tune_journal, edits):
    from trajscale import tune

    data, problem = tune_journal
    lines = data.splitlines(keepends=True)
    for at, kind, arg in edits:
        i = at % len(lines)
        if kind == "drop":
            del lines[i]
        elif kind == "repeat":
            lines.insert(i, lines[i])
        elif kind == "cut":
            lines[i] = lines[i][: arg % (len(lines[i]) + 1)]
        elif kind == "garble":
            j = arg % len(lines[i])
            lines[i] = lines[i][:j] + bytes([arg % 256]) + lines[i][j + 1 :]
        else:
            j = arg % len(lines)
            lines[i], lines[j] = lines[j], lines[i]
        if not lines:
            break
    path = tmp_path_factory.mktemp("j") / "study.journal"
    path.write_bytes(b"".join(lines))
    try:
        study = tune.open_study(problem, path)
        tune.trial_rows(study)
        tune.simulation_rows(problem, study)
    except ts.ScenarioError as err:  # SpecError: names the journal
        assert "\n" not in str(err) and len(str(err)) < 600


grid_text = st.text(alphabet=st.sampled_from(list("abt_.=:,-+0123456789elognoaninf []\"'\\\n\u00e9")), max_size=30)


@settings(max_examples=int(os.environ.get("FUZZ_CASES", "200")))
@given(st.lists(st.one_of(grid_text, st.sampled_from(["t_check=0.02:0.2:5", "e1=1e300:1e-300:3:log", "x=1:2:1e9", "t_check=nan,inf", "=", "a=b=c", "t_check=0:1:0"])), min_size=1, max_size=3))
def test_grid_and_space_specs_parse_or_fail_typed(specs):
    from trajscale import sweep, tune

    for parse, error in ((sweep.parse_grid, sweep.SweepError), (tune.parse_space, tune.SpecError)):
        try:
            parsed = parse(specs)
        except error as err:
            assert "\n" not in str(err) and len(str(err)) < 600, str(err)
            continue
        assert set(parsed) <= {s.partition("=")[0].strip() for s in specs}
        if parse is sweep.parse_grid:
            assert sweep.size(parsed) == math.prod(len(v) for v in parsed.values())


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """A small sweep's folder (its problem.json and results.jsonl)."""
    from trajscale import sweep

    out = tmp_path_factory.mktemp("sweep") / "s"
    sweep.run("paper_sim2", {"t_check": [0.05, 0.1]}, out, threads=1, progress=False, echo=False)
    return {name: (out / name).read_bytes() for name in ("problem.json", "results.jsonl")}


@settings(max_examples=int(os.environ.get("FUZZ_CASES", "10")))
@given(st.sampled_from(["problem.json", "results.jsonl"]), st.integers(0, 10**6), st.binary(max_size=8), st.integers(0, 40))
def test_a_tampered_sweep_folder_resumes_or_is_refused_in_one_line(tmp_path_factory, swept, name, at, insert, cut):
    pytest.importorskip("pyarrow")
    from trajscale import sweep

    out = tmp_path_factory.mktemp("s") / "s"
    out.mkdir()
    for file, data in swept.items():
        (out / file).write_bytes(data)
    data = swept[name]
    i = at % (len(data) + 1)
    (out / name).write_bytes(data[:i] + insert + data[i + cut :])
    try:
        results = sweep.run("paper_sim2", {"t_check": [0.05, 0.1]}, out, threads=1, progress=False, echo=False, force=True)
    except (ts.ScenarioError, OutputError) as err:  # SweepError, OutputError: one line naming the folder
        assert "\n" not in str(err) and len(str(err)) < 600 and str(out) in str(err), str(err)
        return
    # Resumed: every grid point once, each a whole result.
    assert sorted(r["params"]["t_check"] for r in results) == [0.05, 0.1]
