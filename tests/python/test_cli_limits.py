"""Bounded work: absurd settings are refused before anything runs, thread counts are capped,
and bad counts or grids run nothing. Each case is the user's command and its outcome."""

import os

import pytest

from test_cli_outputs import one_line_error, trajscale
from trajscale.batch import cores, threads_for

ABSURD = 'name = "x"\n[robot]\nname = "positioning_tool"\n[path.paper_circle]\n[scaler]\nmin_rate = 1e-300\npolicy = { e1 = 0.0, e2 = 1e-300 }\n[[runs]]\nname = "a"\ntiming = "error"\n'


def test_a_run_of_absurd_length_is_refused_before_it_starts(tmp_path):
    path = tmp_path / "absurd.toml"
    path.write_text(ABSURD)
    line = one_line_error(trajscale("run", str(path), "--out", str(tmp_path / "out")))
    assert "scaler.min_rate" in line and "could last" in line and "sim.max_time" in line
    assert not (tmp_path / "out").exists()


def test_sim_max_time_bounds_it_instead(tmp_path):
    path = tmp_path / "bounded.toml"
    path.write_text(ABSURD.replace("[scaler]", "[sim]\nmax_time = 3.0\n[scaler]"))
    assert trajscale("run", str(path), "--out", str(tmp_path / "out")).returncode == 0
    assert (tmp_path / "out" / "a.csv").read_text().count("\n") == 3002  # header + ticks 0..3000 ms


def test_more_threads_than_cores_are_capped():
    assert threads_for(100000) == cores() == threads_for(0)
    with pytest.raises(ValueError):
        threads_for(-1)


def test_compare_with_a_huge_thread_count_runs_on_the_cores(tmp_path):
    result = trajscale("compare", "paper_sim2", "--payload", "0", "--friction", "0", "--limit-scale", "1", "--threads", "100000", "--out", str(tmp_path / "c"), "--no-progress")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "c" / "compare.csv").read_text().count("\n") == 8  # header, 4 methods, 3 stretched twins


@pytest.mark.parametrize("command", ["sweep", "compare"])
def test_a_negative_thread_count_runs_nothing(tmp_path, command):
    extra = ["--grid", "t_check=0.05"] if command == "sweep" else []
    result = trajscale(command, "paper_sim2", *extra, "--threads", "-1", "--out", str(tmp_path / "o"))
    assert result.returncode == 2 and "--threads -1: must be 0 (every core) or a positive number" in result.stderr
    assert "wrote" not in result.stdout and not (tmp_path / "o").exists()


@pytest.mark.parametrize("grid, words", [("e1=0:1:0", "n must be a whole number of at least 1"), ("e1=0:1", "needs a count: lo:hi:n"), ("=1", "expected KEY=")])
def test_an_empty_or_bad_grid_runs_nothing_and_says_why(tmp_path, grid, words):
    line = one_line_error(trajscale("sweep", "paper_sim2", "--grid", grid, "--out", str(tmp_path / "s")), "sweep")
    assert words in line, line
    assert not (tmp_path / "s").exists()


def test_a_large_grid_says_how_long_it_will_take(tmp_path, monkeypatch):
    from trajscale import scenario, sweep

    monkeypatch.setattr(sweep, "LARGE_GRID", 3)
    message = sweep.estimate(scenario.builtin("paper_sim2"), "scaled", 10**8, 2)
    assert message.startswith("sweep: 100000000 runs, about ") and "days" in message and "on 2 threads" in message
