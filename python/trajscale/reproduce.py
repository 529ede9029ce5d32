"""``trajscale reproduce``: both simulations of the paper, six runs, CSVs, figures and a summary,
written atomically into one folder."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Iterator, Mapping

from trajscale import scenario
from trajscale.output import AtomicDir, add_out_arguments, dumps
from trajscale.simulation import Trace, simulate_scenario, summaries

#: The paper's circle (docs/positioning-tool.md), for the figures.
CENTRE, RADIUS = (0.18, 0.75), 0.08

#: (scenario, figure of the CoM paths, figure of the travel times) per simulation.
SIMULATIONS = {
    "sim1": ("paper_sim1", "fig5.png", "fig6.png"),
    "sim2": ("paper_sim2", "fig7.png", "fig8.png"),
}


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``trajscale reproduce``."""
    parser = sub.add_parser("reproduce", help="run the paper's two simulations; write CSVs, figures 5-8, summary.json")
    add_out_arguments(parser, default="out/paper")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    run(args.out, figures=not args.no_figures, force=args.force)
    return 0


def run(out: str | os.PathLike[str] = "out/paper", *, figures: bool = True, echo: bool = True, force: bool = False) -> dict:
    """Runs both simulations and writes ``sim*/RUN.csv``, figures and ``summary.json`` (each run's
    figures of merit and resolved settings) into ``out``; returns the summary."""
    AtomicDir(out, force=force)  # refuse a bad --out before simulating
    loaded = {sim: scenario.builtin(name) for sim, (name, _, _) in SIMULATIONS.items()}
    results = {sim: simulate_scenario(s) for sim, s in loaded.items()}
    summary = {sim: summaries(loaded[sim], runs) for sim, runs in results.items()}
    with AtomicDir(out, force=force, command="reproduce") as tmp:
        for sim, runs in results.items():
            (tmp / sim).mkdir()
            for name, trace in runs.items():
                trace.to_csv(tmp / sim / f"{name}.csv")
        if figures:
            _figures(results, tmp)
        (tmp / "summary.json").write_text(dumps(summary, indent=2) + "\n")
    if echo:
        print(format_table(summary))
        print(f"\nwrote {out}/ (sim1/, sim2/, fig5-8.png, summary.json)")
    return summary


def _figures(results: Mapping[str, Mapping[str, Trace]], tmp: Path) -> None:
    from trajscale import plots

    for sim, (name, paths_fig, times_fig) in SIMULATIONS.items():
        runs = results[sim]
        label = f"{sim} ({name})"
        plots.com_paths(runs, CENTRE, RADIUS, f"Path of the arm's centre of mass, {label}", tmp / paths_fig)
        plots.travel_times(runs, f"Time of the motion, {label}", tmp / times_fig)
        plots.errors_and_rates(runs, f"Error and rate, {label}", tmp / f"{sim}_error_rate.png")


COLUMNS = [
    ("travel_time", "travel [s]", "{:.3f}"),
    ("max_error", "max err", "{:.2f}"),
    ("max_error_2nd_half", "max err 2nd half", "{:.2f}"),
    ("rms_error", "rms err", "{:.2f}"),
    ("unit", "unit", "{}"),
    ("path_length", "tool path [m]", "{:.4f}"),
    ("max_torque", "max |tau| per joint", None),
    ("saturation_time", "saturated [s]", "{:.3f}"),
]


def _rows(summary: Mapping[str, Mapping[str, dict]]) -> Iterator[list[str]]:
    for sim, runs in summary.items():
        for name, s in runs.items():
            cells = [sim, name]
            for key, _, fmt in COLUMNS:
                value = s[key]
                if fmt is None:
                    cells.append(", ".join("-" if v is None else f"{v:.3g}" for v in value))
                else:
                    cells.append("-" if value is None else fmt.format(value))
            yield cells


def format_table(summary: Mapping[str, Mapping[str, dict]]) -> str:
    """The summary as an aligned text table."""
    header = ["sim", "run"] + [title for _, title, _ in COLUMNS]
    rows = [header, *_rows(summary)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(c.rjust(w) if i > 1 else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))) for r in rows]
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(lines)
