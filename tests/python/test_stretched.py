"""The stretched twin (the plan retimed uniformly to an error-based run's travel time, no feedback)
against an independent reference: a fixed-timing run of the same plan with its duration
overridden in the scenario (the paper's circle built with ``duration = T``, the UR5's waypoints at
times scaled by ``T / 4.8``)."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from trajscale import compare, scenario, stretched, sweep

SCRIPT = Path(sys.executable).with_name("trajscale")
FIGURES = ("travel_time", "max_error", "max_error_2nd_half", "rms_error", "path_length", "saturation_time")
PAPER = scenario.builtin("paper_sim2")
UR5_TIMES = [0.0, 1.0, 1.6, 2.2, 3.6, 4.2, 4.8]


def circle_of_duration(duration, **unknowns):
    """The paper's ``none`` run of a circle planned to take ``duration`` [s]."""
    (result,) = PAPER.evaluate("none", [{"path.paper_circle.duration": duration, **unknowns}])
    return result


def same(twin, reference):
    for key in FIGURES:
        assert twin[key] == pytest.approx(reference[key], rel=1e-9, abs=1e-12), key


@pytest.mark.parametrize("run", ["scaled", "nearest"])
def test_twin_is_the_plan_planned_for_the_same_time(run):
    (result,) = PAPER.evaluate(run, [{}])
    (twin,) = stretched.twins(PAPER, run, [{}], [result])
    assert twin["status"] == "ok" and twin["finished"]
    same(twin, circle_of_duration(result["travel_time"]))


def test_twin_of_a_waypoint_plan_is_the_plan_with_its_times_scaled():
    ur5 = scenario.builtin("ur5_pick_place")
    (result,) = ur5.evaluate("semi_constant", [{"payload": 1.0}])
    (twin,) = stretched.twins(ur5, "semi_constant", [{"payload": 1.0}], [result])
    scale = result["travel_time"] / UR5_TIMES[-1]
    (reference,) = ur5.evaluate("none", [{"payload": 1.0, "path.waypoints.times": [t * scale for t in UR5_TIMES]}])
    same(twin, reference)


def test_a_twin_needs_a_positive_time():
    (result,) = PAPER.evaluate("scaled", [{}])
    (twin,) = PAPER.evaluate("scaled", [{}], None, 1, [-1.0])
    assert "stretched" in twin["error"] and "-1" in twin["error"]
    assert stretched.twins(PAPER, "scaled", [{}], [{**result, "finished": False}])[0]["status"] == "skipped"


def test_run_pairs_every_error_based_run_with_its_twin(tmp_path):
    result = subprocess.run([str(SCRIPT), "run", "paper_sim2", "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert "stretched" not in summary["none"]
    for run in ("scaled", "nearest"):
        twin = summary[run]["stretched"]
        same(twin, circle_of_duration(summary[run]["travel_time"]))
        assert summary[run]["error_ratio"] == pytest.approx(summary[run]["max_error_2nd_half"] / twin["max_error_2nd_half"], rel=1e-12)
        assert any(line.split()[1:2] == [f"{run}/stretched"] for line in result.stdout.splitlines())
    # the paper's own settings lose to the plan stretched to their time; the nearest variant wins
    assert summary["scaled"]["error_ratio"] > 1.5 and summary["nearest"]["error_ratio"] < 0.7


def test_compare_has_the_twin_as_a_method_at_every_grid_point(tmp_path):
    rows = compare.run("paper_sim2", tmp_path / "c", payloads=[0.0, 1.0], frictions=[1.5], limit_scales=[0.8], progress=False, figures=False, echo=False)
    for point in ({"payload": 0.0, "friction": 1.5, "limit_scale": 0.8}, {"payload": 1.0, "friction": 1.5, "limit_scale": 0.8}):
        (run,) = [r for r in rows if r["run"] == "scaled" and all(r[k] == v for k, v in point.items())]
        (twin,) = [r for r in rows if r["run"] == "scaled/stretched" and all(r[k] == v for k, v in point.items())]
        same(twin, circle_of_duration(run["travel_time"], **point))


def test_sweep_reports_the_twin_of_each_front_point_and_the_stretched_curve(tmp_path):
    out = tmp_path / "s"
    sweep.run("paper_sim2", {"t_check": [0.05, 0.2], "slowdown": [0.6, 0.9]}, out, progress=False, echo=False)
    with open(out / "pareto.csv") as f:
        front = list(csv.DictReader(f))
    assert front
    for row in front:
        reference = circle_of_duration(float(row["travel_time"]))
        assert float(row["stretched_max_error_2nd_half"]) == pytest.approx(reference["max_error_2nd_half"], rel=1e-9)
    with open(out / "stretched.csv") as f:
        curve = list(csv.DictReader(f))
    assert len(curve) == stretched.CURVE_POINTS
    for point in (curve[0], curve[-1]):
        reference = circle_of_duration(float(point["duration"]))
        assert float(point["max_error_2nd_half"]) == pytest.approx(reference["max_error_2nd_half"], rel=1e-9)
