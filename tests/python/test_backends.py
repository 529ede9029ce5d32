"""The local backend and the result tables: chunks come back in order, failures are retried but
bad input is not, and a sweep's Parquet table is its results with every setting."""

import json

import pytest

from trajscale import scenario, sweep
from trajscale.backends import Backend, evaluate_chunks, map_chunks
from trajscale.batch import chunks
from trajscale.results import flatten, read_table, settings_columns, write_table
from trajscale._core import SCALER_KEYS


def square_all(part, threads):
    return [x * x for x in part]


def test_chunks_come_back_in_order():
    parts = list(chunks(iter(range(23)), 5))
    assert [len(p) for p in parts] == [5, 5, 5, 5, 3]
    result = list(map_chunks(square_all, iter(parts), Backend()))
    assert [x for part in result for x in part] == [x * x for x in range(23)]


def test_a_failing_chunk_is_retried_and_bad_input_is_not():
    calls = []

    def flaky(part, threads):
        calls.append(part)
        if calls.count(part) < 3:
            raise RuntimeError("worker lost")
        return part

    assert list(map_chunks(flaky, ["a", "b"], Backend(retries=2))) == ["a", "b"]
    assert calls == ["a"] * 3 + ["b"] * 3
    calls.clear()
    with pytest.raises(RuntimeError):
        list(map_chunks(flaky, ["a"], Backend(retries=1)))
    assert len(calls) == 2

    def bad(part, threads):
        calls.append(part)
        raise ValueError("bad setting")

    calls.clear()
    with pytest.raises(ValueError, match="bad setting"):
        list(map_chunks(bad, ["a"], Backend(retries=3)))
    assert calls == ["a"]


def test_chunking_does_not_change_the_results():
    paper = scenario.builtin("paper_sim2")
    rows, points = [{"e1": 0.1 * (i + 1)} for i in range(4)], [{"payload": 0.0}, {"payload": 0.5}]
    whole = paper.evaluate("scaled", [{**r, **p} for r in rows for p in points], None, 1)
    parts = list(evaluate_chunks(paper, "scaled", rows, points, backend=Backend(chunk=3, threads=2)))
    assert [len(p) for p in parts] == [3, 3, 2] and [r for p in parts for r in p] == whole


def test_bad_backends_are_named():
    with pytest.raises(ValueError, match="kind"):
        Backend("dask")
    with pytest.raises(ValueError, match="chunk"):
        Backend(chunk=-1)


def test_tables_flatten_lists_and_read_back(tmp_path):
    rows = [{"a": 1, "friction": [0.0, 1.5], "name": "x", "slew": None}, {"a": 2.5, "friction": [0.1, 3.0], "name": "y", "slew": 2.0, "error": "boom"}]
    assert flatten(rows[0]) == {"a": 1, "friction_0": 0.0, "friction_1": 1.5, "name": "x", "slew": None}
    assert flatten({"plant": {"payload": {"mass": 1.0}, "viscous": [0.0, 1.5]}}) == {"plant.payload.mass": 1.0, "plant.viscous_0": 0.0, "plant.viscous_1": 1.5}
    assert settings_columns({"t_check": 0.1, "plant.limit_scale": 0.8, "payload": 1.0}) == {"scaler.t_check": 0.1, "plant.limit_scale": 0.8, "payload": 1.0}
    parquet, csv_path = write_table(rows, tmp_path / "t")
    back = read_table(parquet)
    assert back == [{"a": 1.0, "friction_0": 0.0, "friction_1": 1.5, "name": "x", "slew": None, "error": None}, {"a": 2.5, "friction_0": 0.1, "friction_1": 3.0, "name": "y", "slew": 2.0, "error": "boom"}]
    lines = csv_path.read_text().splitlines()
    assert lines[0] == "a,friction_0,friction_1,name,slew,error" and lines[1] == "1,0.0,1.5,x,," and lines[2] == "2.5,0.1,3.0,y,2.0,boom"


def test_sweep_parquet_holds_every_setting_and_metric_of_every_run(tmp_path):
    grid = {"e1": [0.2, 0.4], "mode": ["total", "remaining"]}
    results = sweep.run("paper_sim2", grid, tmp_path, progress=False, echo=False)
    rows = read_table(tmp_path / "results.parquet")
    assert len(rows) == len(results) == 4
    lines = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    for row, line in zip(rows, lines):
        assert {k: row[SCALER_KEYS[k]] for k in line["params"]} == line["params"]
        assert row["travel_time"] == line["travel_time"] and row["max_error_2nd_half"] == line["max_error_2nd_half"]
        # the run's own settings, from paper_sim2.toml
        assert row["scaler.t_check"] == 0.05 and row["plant.friction.viscous_1"] == 1.5 and row["robot.name"] == "positioning_tool"


def test_the_cli_options_name_the_backend():
    import argparse

    from trajscale import backends

    parser = argparse.ArgumentParser()
    parser.add_argument("--threads", type=int, default=0)
    backends.add_arguments(parser)
    assert backends.from_args(parser.parse_args([])) == Backend()
    assert backends.from_args(parser.parse_args(["--ray", "--chunk", "8"])) == Backend("ray", chunk=8)
    assert backends.from_args(parser.parse_args(["--ray", "auto", "--retries", "1", "--threads", "2"])) == Backend("ray", address="auto", threads=2, retries=1)
