"""The Ray backend on a local runtime (2 CPUs, no dashboard): a sweep, a tune and a compare give
exactly the local backend's results, in the same order, and a chunk whose worker dies is run
again."""

import os
import sys

import pytest

ray = pytest.importorskip("ray")

from trajscale import compare, scenario, sweep, tune  # noqa: E402
from trajscale.backends import Backend, map_chunks  # noqa: E402
from trajscale.results import read_table  # noqa: E402

RAY = Backend("ray", chunk=5)


@pytest.fixture(scope="module", autouse=True)
def runtime():
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    # the workers cannot import this test module: its functions travel by value
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    yield
    ray.shutdown()


def test_a_sweep_gives_the_local_rows_in_the_same_order(tmp_path):
    grid = {"e1": [0.1, 0.3, 0.6], "slowdown": [0.6, 0.75, 0.9], "mode": ["total", "remaining"]}
    local = sweep.run("paper_sim2", grid, tmp_path / "local", progress=False, echo=False, backend=Backend(chunk=4))
    on_ray = sweep.run("paper_sim2", grid, tmp_path / "ray", progress=False, echo=False, backend=RAY)
    assert len(local) == 18 and on_ray == local
    assert (tmp_path / "ray" / "results.jsonl").read_bytes() == (tmp_path / "local" / "results.jsonl").read_bytes()
    assert read_table(tmp_path / "ray" / "results.parquet") == read_table(tmp_path / "local" / "results.parquet")


def test_a_compare_gives_the_local_rows_with_their_stretched_twins(tmp_path):
    kwargs = dict(payloads=[0.0, 0.5], frictions=[1.5], limit_scales=[1.0, 0.8], progress=False, figures=False, echo=False)
    local = compare.run("paper_sim2", tmp_path / "local", backend=Backend(), **kwargs)
    on_ray = compare.run("paper_sim2", tmp_path / "ray", backend=RAY, **kwargs)
    # paper_sim2's runs none, scaled, nearest, speed_aware and the three error-based runs' twins
    assert len(local) == 7 * 4 and on_ray == local
    assert (tmp_path / "ray" / "compare.csv").read_bytes() == (tmp_path / "local" / "compare.csv").read_bytes()


def test_a_tune_gives_the_local_trials(tmp_path):
    space = tune.parse_space(["e1=0.1:2", "slowdown=0.5:0.95"])
    grid = tune.unknowns_grid(scenario.builtin("paper_sim2"), (0.0, 0.5), (1.5,), (1.0,))
    kwargs = dict(trials=6, batch=3, robust=True, unknowns=grid, constraints=[tune.parse_constraint("max_error_2nd_half<=6")], progress=False, echo=False)
    local = tune.run("paper_sim2", space, tmp_path / "local", backend=Backend(), **kwargs)
    on_ray = tune.run("paper_sim2", space, tmp_path / "ray", backend=RAY, **kwargs)
    assert on_ray["trials"] == 6 and on_ray["front"] == local["front"] and on_ray["check"] == local["check"]
    assert read_table(tmp_path / "ray" / "simulations.parquet") == read_table(tmp_path / "local" / "simulations.parquet")


def die_once(part, threads):
    """Kills its worker process the first time it sees a part (a lost worker), then answers."""
    marker, value = part
    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)
    return value * 10


def test_a_chunk_whose_worker_dies_is_run_again(tmp_path):
    parts = [(str(tmp_path / f"seen{i}"), i) for i in range(3)]
    assert list(map_chunks(die_once, parts, Backend("ray", retries=2))) == [0, 10, 20]
    assert all(os.path.exists(m) for m, _ in parts)
    with pytest.raises(ray.exceptions.WorkerCrashedError):  # without retries the loss is an error
        list(map_chunks(die_once, [(str(tmp_path / "again"), 0)], Backend("ray", retries=0)))


def fail_always(part, threads):
    raise ValueError(f"bad part {part}")


def test_bad_input_on_a_worker_is_raised_as_itself():
    with pytest.raises(ValueError, match="bad part 1"):
        list(map_chunks(fail_always, [1], Backend("ray")))


def test_default_chunks_give_each_cpu_one_within_bounds():
    from trajscale.backends import RAY_MAX_CHUNK, RAY_MIN_CHUNK

    ray_backend = Backend("ray")
    assert ray_backend.chunk_size(300) == 150  # 2 CPUs
    assert ray_backend.chunk_size(10) == RAY_MIN_CHUNK and ray_backend.chunk_size(10**5) == RAY_MAX_CHUNK
    assert Backend("ray", chunk=7).chunk_size(100) == 7


def sleepy(part, threads):
    import time

    time.sleep(0.02 * (part * 7 % 5))  # later parts often finish first
    return part


def test_many_lazy_parts_come_back_in_order():
    assert list(map_chunks(sleepy, iter(range(40)), Backend("ray"))) == list(range(40))
