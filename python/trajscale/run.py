"""``trajscale run``: every run of a scenario, each error-based one beside its stretched twin (the
plan retimed uniformly to the same travel time); one CSV per run and ``summary.json``. A run that
fails is recorded with its error and the others still run."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from trajscale import options, report, stretched
from trajscale import scenario as scenarios
from trajscale.output import AtomicDir, check_target, dumps
from trajscale.scenario import Scenario
from trajscale.simulation import Trace, simulate, summary


def failed(scenario: Scenario, name: str, err: Exception) -> dict[str, Any]:
    """The ``summary.json`` entry of a run that failed: its status, error, timing, unit, settings."""
    return {"status": "failed", "error": str(err), "timing": scenario.timing(name), "unit": scenario.unit(name), "settings": scenarios.settings(scenario, name)}


def run_scenario(scenario: Scenario, *, fail_fast: bool = False) -> tuple[dict[str, Trace], dict[str, dict[str, Any]]]:
    """Simulates every run of ``scenario``: the traces of those that ran and every run's
    ``summary.json`` entry (:func:`trajscale.simulation.summary`, or :func:`failed`); an
    error-based run's entry holds its ``stretched`` twin and the ``error_ratio`` of their
    2nd-half errors. Settings the scenario's schema refuses are the user's mistake, raised
    (``ScenarioError``) before anything runs; a run that fails while it runs (toppra without a
    solution, a diverging plant) is recorded and the others still run. With ``fail_fast`` the
    runs after the first failure are not simulated."""
    for name in scenario.runs:
        scenario.check(name, [{}])
    traces: dict[str, Trace] = {}
    entries: dict[str, dict[str, Any]] = {}
    for name in scenario.runs:
        try:
            trace = simulate(scenario, name)
        except ValueError as err:  # trajscale's errors (a diverging plant, toppra without a solution)
            entries[name] = failed(scenario, name, err)
            if fail_fast:
                break
            continue
        traces[name] = trace
        entries[name] = summary(scenario, name, trace)
        if stretched.error_based(scenario, name):
            (twin,) = stretched.twins(scenario, name, [{}], [trace.summary])
            entries[name]["stretched"] = twin
            entries[name]["error_ratio"] = stretched.ratio(trace.summary["max_error_2nd_half"], twin.get("max_error_2nd_half"))
            if fail_fast and twin["status"] == "failed":
                break
    return traces, entries


def finish(summary: dict[str, dict[str, dict[str, Any]]], name: str) -> int:
    """Prints each failure and their count last (on stderr); the exit status: 1 if any failed."""
    errors = report.failures(summary)
    for line in errors:
        print(f"{name}: failed: {line}", file=sys.stderr)
    if errors:
        print(f"{name}: {options.failures_line(len(errors), report.count(summary))}", file=sys.stderr)
    return 1 if errors else 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``trajscale run``."""
    parser = sub.add_parser("run", help="run every run of a scenario beside its stretched twin; write one CSV per run and summary.json")
    parser.add_argument("scenario", help=f"a scenario TOML file, or a shipped one ({', '.join(scenarios.builtin_names())})")
    options.add_out(parser, default=None)
    options.add_fail_fast(parser)
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    check_target(args.out, force=args.force)
    loaded = scenarios.load(args.scenario)
    traces, entries = run_scenario(loaded, fail_fast=args.fail_fast)
    with AtomicDir(args.out, force=args.force, command="run") as tmp:
        for name, trace in traces.items():
            trace.to_csv(tmp / f"{name}.csv")
        (tmp / "summary.json").write_text(dumps(entries, indent=2) + "\n")
    print(report.format_table({loaded.name: entries}, group="scenario"))
    print(f"\nwrote {args.out}/")
    return finish({loaded.name: entries}, "trajscale run")
