"""The local backend and the result tables: chunks come back in order, failures are retried but
bad input is not, and a sweep's Parquet table is its results with every setting."""

import json

import pytest

from trajscale import scenario, sweep
from trajscale.backends import Backend, chunks, map_chunks
from trajscale.batch import run_batch
from trajscale.results import flatten, read_table, write_table
from trajscale.simulation import simulate_many


def square_all(part, threads):
    return [x * x for x in part]


def test_chunks_come_back_in_order_and_on_result_follows_it():
    seen = []
    parts = chunks(list(range(23)), 5)
    assert [len(p) for p in parts] == [5, 5, 5, 5, 3]
    result = map_chunks(square_all, parts, Backend(), on_result=lambda i, r: seen.append((i, r)))
    assert [x for part in result for x in part] == [x * x for x in range(23)]
    assert seen == list(enumerate(result))


def test_a_failing_chunk_is_retried_and_bad_input_is_not():
    calls = []

    def flaky(part, threads):
        calls.append(part)
        if calls.count(part) < 3:
            raise RuntimeError("worker lost")
        return part

    assert map_chunks(flaky, ["a", "b"], Backend(retries=2)) == ["a", "b"]
    assert calls == ["a"] * 3 + ["b"] * 3
    calls.clear()
    with pytest.raises(RuntimeError):
        map_chunks(flaky, ["a"], Backend(retries=1))
    assert len(calls) == 2

    def bad(part, threads):
        calls.append(part)
        raise ValueError("bad setting")

    calls.clear()
    with pytest.raises(ValueError, match="bad setting"):
        map_chunks(bad, ["a"], Backend(retries=3))
    assert calls == ["a"]


def test_chunking_does_not_change_the_results():
    base = scenario.builtin("paper_sim2").runs["scaled"]
    settings = [{**base, "e1": 0.1 * (i + 1)} for i in range(7)]
    whole = simulate_many(settings, threads=1)
    assert run_batch(settings, progress=False, backend=Backend(chunk=3, threads=2)) == whole


def test_bad_backends_are_named():
    with pytest.raises(ValueError, match="kind"):
        Backend("dask")
    with pytest.raises(ValueError, match="chunk"):
        Backend(chunk=-1)


def test_tables_flatten_lists_and_read_back(tmp_path):
    rows = [{"a": 1, "friction": [0.0, 1.5], "name": "x", "slew": None}, {"a": 2.5, "friction": [0.1, 3.0], "name": "y", "slew": 2.0, "error": "boom"}]
    assert flatten(rows[0]) == {"a": 1, "friction_0": 0.0, "friction_1": 1.5, "name": "x", "slew": None}
    parquet, csv_path = write_table(rows, tmp_path / "t")
    back = read_table(parquet)
    assert back == [{"a": 1.0, "friction_0": 0.0, "friction_1": 1.5, "name": "x", "slew": None, "error": None}, {"a": 2.5, "friction_0": 0.1, "friction_1": 3.0, "name": "y", "slew": 2.0, "error": "boom"}]
    lines = csv_path.read_text().splitlines()
    assert lines[0] == "a,friction_0,friction_1,name,slew,error" and lines[1] == "1,0.0,1.5,x,," and lines[2] == "2.5,0.1,3.0,y,2.0,boom"


def test_sweep_parquet_holds_every_setting_and_metric_of_every_run(tmp_path):
    grid = {"e1": [0.2, 0.4], "mode": ["total", "remaining"]}
    results = sweep.run("paper_sim2", grid, tmp_path, progress=False, echo=False)
    rows = read_table(tmp_path / "results.parquet")
    base = scenario.builtin("paper_sim2").runs["scaled"]
    assert len(rows) == len(results) == 4
    lines = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    for row, line in zip(rows, lines):
        assert {k: row[k] for k in line["params"]} == line["params"]
        assert row["travel_time"] == line["travel_time"] and row["max_error_2nd_half"] == line["max_error_2nd_half"]
        assert row["t_check"] == base["t_check"] and row["friction_1"] == base["friction"][1] and row["timing"] == "error"
