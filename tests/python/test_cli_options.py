"""One CLI: every command is registered by the module of its name, shares the options' spelling and
the ``--metric`` choices, and reads ranges with the one grammar (``lo:hi:n`` means n values
everywhere)."""

import argparse

import numpy as np
import pytest

from trajscale import cli, options, sweep, tune


def subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = cli.build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


def flags(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {flag: a for a in parser._actions for flag in a.option_strings}


def test_each_command_lives_in_the_module_of_its_name():
    commands = subcommands()
    assert sorted(commands) == sorted(cli.COMMANDS)
    for name, parser in commands.items():
        assert parser.get_default("func").__module__ == f"trajscale.{name}"


def test_metric_has_the_same_choices_in_every_command():
    having = {name: flags(p)["--metric"] for name, p in subcommands().items() if "--metric" in flags(p)}
    assert sorted(having) == ["compare", "sweep", "tune"]
    for action in having.values():
        assert tuple(action.choices) == options.METRICS and action.default == options.DEFAULT_METRIC


def test_many_run_commands_share_their_options():
    for name in ("compare", "sweep", "tune"):
        have = flags(subcommands()[name])
        for flag in ("--out", "--force", "--threads", "--no-progress", "--ray", "--chunk", "--retries", "--fail-fast"):
            assert flag in have, (name, flag)
    for name in ("run", "reproduce"):
        assert "--fail-fast" in flags(subcommands()[name])


@pytest.mark.parametrize("text, values", [("0.1:1:10", np.linspace(0.1, 1, 10)), ("1:100:3:log", [1.0, 10.0, 100.0]), ("2:2:1", [2.0])])
def test_a_count_means_the_same_values_in_sweep_and_tune(text, values):
    np.testing.assert_allclose(sweep.parse_grid([f"e1={text}"])["e1"], values, rtol=1e-15)
    np.testing.assert_allclose(tune.parse_space([f"e1={text}"])["e1"].choices, values, rtol=1e-15)


def test_without_a_count_tune_samples_and_sweep_asks_for_the_count():
    assert tune.parse_space(["e1=0.1:1:log"])["e1"] == tune.Dimension("e1", 0.1, 1.0, log=True)
    with pytest.raises(sweep.SweepError, match="lo:hi:n"):
        sweep.parse_grid(["e1=0.1:1"])


@pytest.mark.parametrize("text", ["1:2:0", "1:2:x", "2:1:3", "0:1:3:log", "1:2:3:4", "a:2"])
def test_bad_ranges_are_refused_alike(text):
    with pytest.raises(options.OptionError):
        options.parse_range(text)
    with pytest.raises(sweep.SweepError):
        sweep.parse_grid([f"e1={text}"])
    with pytest.raises(tune.SpecError):
        tune.parse_space([f"e1={text}"])
