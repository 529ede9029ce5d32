"""``trajscale compare`` and ``trajscale sweep``: the files and keys they promise, what the table
must show under known conditions, the Pareto front against brute force, and resuming."""

import csv
import json

import pytest

from trajscale import compare, sweep
from trajscale.scenario import ScenarioError

ROW_KEYS = {"run", "status", "payload", "friction", "limit_scale", "travel_time", "max_error_2nd_half", "rms_error", "saturation_time", "finished", "unit", "error"}
# each error-based method is followed by its stretched twin (the plan retimed to the same time)
METHODS = ("none", "hollerbach", "toppra", "torque_limited", "semi_constant", "semi_constant/stretched", "hyperbolic", "hyperbolic/stretched", "smooth", "smooth/stretched", "nearest", "nearest/stretched", "speed_aware", "speed_aware/stretched")


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare") / "out"
    rows = compare.run("paper_compare", out, progress=False, echo=False)
    return out, rows


def pick(rows, method, payload=0.0, friction=1.5, limit_scale=1.0):
    (row,) = [r for r in rows if (r["run"], r["payload"], r["friction"], r["limit_scale"]) == (method, payload, friction, limit_scale)]
    return row


def test_compare_writes_every_method_at_every_grid_point(compared):
    out, rows = compared
    assert (out / "compare.png").is_file()
    data = json.loads((out / "compare.json").read_text())
    assert data == rows and len(rows) == len(METHODS) * 27
    assert ROW_KEYS <= set(rows[0])
    assert [r["run"] for r in rows[::27]] == list(METHODS)
    with open(out / "compare.csv") as f:
        assert len(list(csv.DictReader(f))) == len(rows)
    assert all(r["finished"] and r["status"] == "ok" for r in rows)


def test_offline_methods_are_faster_and_toppra_fastest(compared):
    _, rows = compared
    toppra, uniform, nominal = (pick(rows, m)["travel_time"] for m in ("toppra", "hollerbach", "none"))
    assert toppra <= uniform < nominal


def test_offline_methods_pay_for_an_unknown_payload_the_error_based_do_not(compared):
    _, rows = compared
    for method in ("hollerbach", "toppra"):
        assert pick(rows, method, payload=1.0)["max_error_2nd_half"] > 3 * pick(rows, method)["max_error_2nd_half"]
    assert pick(rows, "semi_constant", payload=1.0)["max_error_2nd_half"] < 10.0


def test_pareto_front_matches_brute_force():
    runs = [{"travel_time": t, "max_error_2nd_half": e, "finished": True, "params": {"i": i}} for i, (t, e) in enumerate([(1, 5), (2, 3), (2, 4), (3, 3), (4, 1), (5, 2), (0.5, 9)])]
    front = sweep.pareto_front(runs, y="max_error_2nd_half")
    dominated = lambda r: any(o["travel_time"] <= r["travel_time"] and o["max_error_2nd_half"] <= r["max_error_2nd_half"] and o is not r and (o["travel_time"], o["max_error_2nd_half"]) != (r["travel_time"], r["max_error_2nd_half"]) for o in runs)
    assert [r["params"]["i"] for r in front] == [r["params"]["i"] for r in sorted(runs, key=lambda r: r["travel_time"]) if not dominated(r)]


def test_compare_takes_its_unknowns_as_options(tmp_path):
    rows = compare.run("paper_sim2", tmp_path / "c", payloads=[0.0, 2.0], frictions=[0.0], limit_scales=[1.0], progress=False, figures=False, echo=False)
    methods = ("none", "scaled", "scaled/stretched", "nearest", "nearest/stretched", "speed_aware", "speed_aware/stretched")
    assert [(r["run"], r["payload"]) for r in rows] == [(m, p) for m in methods for p in (0.0, 2.0)]
    heavy, light = pick(rows, "none", 2.0, 0.0), pick(rows, "none", 0.0, 0.0)
    assert heavy["max_error_2nd_half"] > light["max_error_2nd_half"]


def test_sweep_resumes_without_losing_or_repeating_results(tmp_path):
    grid = {"t_check": [0.05, 0.1], "slowdown": [0.7, 0.9]}
    out = tmp_path / "sweep"
    first = sweep.run("paper_sim2", {"t_check": [0.05]}, out, progress=False, echo=False)
    assert len(first) == 1
    # an interruption may leave a half-written last line: it is ignored and run again
    with open(out / "results.jsonl", "a") as f:
        f.write('{"params": {"t_check"')
    results = sweep.run("paper_sim2", grid, out, progress=False, echo=False)
    keys = [json.dumps(r["params"], sort_keys=True) for r in results if "travel_time" in r and len(r["params"]) == 2]
    assert len(keys) == 4 and len(set(keys)) == 4
    assert (out / "pareto.csv").is_file() and (out / "pareto.png").is_file()
    # a larger rate cut gives a longer motion
    by = {(r["params"]["t_check"], r["params"]["slowdown"]): r for r in results if len(r["params"]) == 2}
    assert by[(0.05, 0.7)]["travel_time"] > by[(0.05, 0.9)]["travel_time"]


@pytest.mark.parametrize("spec, key", [(["colour=1,2"], "colour"), (["t_check=-1,0.1"], "t_check"), (["e1=a:b:3"], "e1"), (["e1=0:1:0"], "e1")])
def test_bad_grids_name_the_key(tmp_path, spec, key):
    with pytest.raises(ScenarioError) as info:
        sweep.run("paper_sim2", sweep.parse_grid(spec), tmp_path / "s", progress=False, echo=False)
    assert info.value.field == key and f"--grid {key}" in str(info.value)
    assert not (tmp_path / "s").exists()


def test_grid_syntax():
    grid = sweep.parse_grid(["t_check=0.1:0.3:3", "mode=total,remaining", "rate_slew=none,2", "plant.payload.mass=1:1:1"])
    assert grid == {"t_check": pytest.approx([0.1, 0.2, 0.3]), "mode": ["total", "remaining"], "rate_slew": [None, 2.0], "plant.payload.mass": [1.0]}
    assert sweep.size(grid) == 12 and len(list(sweep.combinations(grid))) == 12


def test_a_huge_grid_is_iterated_not_held():
    grid = sweep.parse_grid(["e1=0:1:10000", "e2=10:20:10000"])
    assert sweep.size(grid) == 10**8
    first = next(iter(sweep.combinations(grid)))
    assert first == {"e1": 0.0, "e2": 10.0}
