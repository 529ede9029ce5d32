"""The error objectives (``--metric``) are the scenario crate's table, exported by the native module:
every name is a figure a run reports, with the value its definition gives from the run's trace."""

import numpy as np

from trajscale import _core, options, scenario


def test_the_metric_names_come_from_rust():
    assert isinstance(_core.METRICS, tuple) and all(isinstance(m, str) for m in _core.METRICS)
    assert options.METRICS == _core.METRICS
    assert options.DEFAULT_METRIC == "max_error_2nd_half" == _core.METRICS[0]
    assert options.FIGURES == ("travel_time", *_core.METRICS)


def test_each_metric_is_a_figure_of_a_run_with_its_definitions_value():
    paper = scenario.builtin("paper_sim1")
    trace, metrics = paper.simulate("none")
    t, e, done = trace["t"], trace["error"], metrics["travel_time"]
    # Each figure from its definition (docs: the run's error in %, the CoM path in m), on the trace.
    expected = {
        "max_error": np.max(e),
        "max_error_2nd_half": np.max(e[(t >= done / 2) & (t <= done)]),
        "rms_error": np.sqrt(np.mean(e[t <= done] ** 2)),
        "saturation_time": np.count_nonzero(trace["saturated"]) * 1e-3,
        "path_length": np.sum(np.linalg.norm(np.diff(trace["p"], axis=0), axis=1)),
    }
    assert sorted(expected) == sorted(_core.METRICS)
    for name in _core.METRICS:
        assert np.isclose(metrics[name], expected[name], rtol=1e-12, atol=1e-12), name
