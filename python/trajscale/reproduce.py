"""``trajscale reproduce``: the scenario runner (:func:`trajscale.run.run_scenario`) applied to the
paper's two shipped scenarios, ``paper_sim1`` and ``paper_sim2``: CSVs, figures 5-8 and a summary,
written atomically into one folder."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any, Mapping

from trajscale import options, report, run as runner
from trajscale import scenario
from trajscale.output import AtomicDir, dumps
from trajscale.simulation import Trace

#: (scenario, figure of the tool paths, figure of the travel times) per simulation.
SIMULATIONS = {
    "sim1": ("paper_sim1", "fig5.png", "fig6.png"),
    "sim2": ("paper_sim2", "fig7.png", "fig8.png"),
}


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``trajscale reproduce``."""
    parser = sub.add_parser("reproduce", help="run the paper's two simulations; write CSVs, figures 5-8, summary.json")
    options.add_out(parser, default="out/paper")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    options.add_fail_fast(parser)
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    summary = run(args.out, figures=not args.no_figures, force=args.force, fail_fast=args.fail_fast)
    return runner.finish(summary, "trajscale reproduce")


def run(out: str | os.PathLike[str] = "out/paper", *, figures: bool = True, echo: bool = True, force: bool = False, fail_fast: bool = False) -> dict:
    """Runs both simulations and writes ``sim*/RUN.csv``, figures and ``summary.json`` (each run's
    figures of merit, stretched twin and resolved settings) into ``out``; returns the summary."""
    AtomicDir(out, force=force)  # refuse a bad --out before simulating
    loaded = {sim: scenario.builtin(name) for sim, (name, _, _) in SIMULATIONS.items()}
    results, summary = {}, {}
    for sim, s in loaded.items():
        results[sim], summary[sim] = runner.run_scenario(s, fail_fast=fail_fast)
    with AtomicDir(out, force=force, command="reproduce") as tmp:
        for sim, runs in results.items():
            (tmp / sim).mkdir()
            for name, trace in runs.items():
                trace.to_csv(tmp / sim / f"{name}.csv")
        if figures:
            _figures(loaded, results, tmp)
        (tmp / "summary.json").write_text(dumps(summary, indent=2) + "\n")
    if echo:
        print(report.format_table(summary))
        print(f"\nwrote {out}/ (sim1/, sim2/, fig5-8.png, summary.json)")
    return summary


def circle(loaded: scenario.Scenario, run: str) -> tuple[tuple[float, float], float]:
    """The centre and radius [m] of run ``run``'s reference circle (its ``[path.paper_circle]``)."""
    task = scenario.settings(loaded, run)["path"]["paper_circle"]
    return tuple(task["centre"]), task["radius"]


def _figures(loaded: Mapping[str, scenario.Scenario], results: Mapping[str, Mapping[str, Trace]], tmp: Path) -> None:
    from trajscale import plots

    for sim, (name, paths_fig, times_fig) in SIMULATIONS.items():
        runs: Mapping[str, Any] = results[sim]
        label = f"{sim} ({name})"
        centre, radius = circle(loaded[sim], loaded[sim].runs[0])
        plots.com_paths(runs, centre, radius, f"Path of the arm's centre of mass, {label}", tmp / paths_fig)
        plots.travel_times(runs, f"Time of the motion, {label}", tmp / times_fig)
        plots.errors_and_rates(runs, f"Error and rate, {label}", tmp / f"{sim}_error_rate.png")
