"""Test configuration: hypothesis profiles (example counts from HYPOTHESIS_MAX_EXAMPLES)."""

import os
import signal

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    max_examples=int(os.environ.get("HYPOTHESIS_MAX_EXAMPLES", "200")),
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=50, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))

import pytest  # noqa: E402

# A suite started in the background (`nohup make test &`) inherits SIGINT ignored, and an ignored
# signal stays ignored across exec: the Ctrl-C tests' subprocesses would never see it. With a
# handler here, every child starts with SIGINT at its default, as under a terminal.
signal.signal(signal.SIGINT, signal.default_int_handler)

#: The paper's task with one run per timing (simulation 2's scaler), for tests that vary settings.
PAPER = """
name = "paper_runs"
[robot]
name = "positioning_tool"
[path.paper_circle]
[plant.friction]
viscous = [0.0, 1.5]
[scaler]
t_check = 0.05
initial_check = true
[[runs]]
name = "none"
timing = "none"
[[runs]]
name = "error"
timing = "error"
[[runs]]
name = "nearest"
timing = "nearest"
[[runs]]
name = "hollerbach"
timing = "hollerbach"
[[runs]]
name = "torque_limited"
timing = "torque_limited"
"""


@pytest.fixture(scope="session")
def paper():
    """``paper(timing, **overrides)``: a Trace of the paper's task with that timing; override keys
    are key paths with ``__`` for ``.`` (``plant__sensor__noise_std=1e-4``)."""
    from trajscale import Trace, simulation
    from trajscale._core import Scenario

    loaded = Scenario.parse(PAPER, "paper_runs.toml")

    def simulate(timing: str, **overrides) -> Trace:
        return simulation.simulate(loaded, timing, {k.replace("__", "."): v for k, v in overrides.items()})

    simulate.scenario = loaded
    return simulate
