"""The ``trajscale`` command line: subcommands for the project's jobs."""

from __future__ import annotations

import argparse
import sys

from trajscale import backends, tune


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(prog="trajscale", description=__doc__)
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command")
    reproduce = sub.add_parser("reproduce", help="run the paper's two simulations; write CSVs, figures 5-8, summary.json")
    reproduce.add_argument("--out", default="out/paper", help="output folder (replaced atomically) [default: out/paper]")
    reproduce.add_argument("--no-figures", action="store_true", help="skip the figures")
    run = sub.add_parser("run", help="run every run of a scenario file; write one CSV per run and summary.json")
    run.add_argument("scenario", help="a scenario TOML file, or the name of a shipped one (paper_sim1, paper_sim2)")
    run.add_argument("--out", required=True, help="output folder (replaced atomically)")
    compare = sub.add_parser("compare", help="every time-scaling method over payload, friction and torque-limit unknowns")
    compare.add_argument("--out", default="out/compare", help="output folder (replaced atomically) [default: out/compare]")
    compare.add_argument("--threads", type=int, default=0, help="worker threads (0: all cores)")
    compare.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep = sub.add_parser("sweep", help="grid over the scaler's parameters; results, Pareto front and plot")
    sweep.add_argument("scenario", help="a scenario TOML file, or a shipped one (paper_sim1, paper_sim2)")
    sweep.add_argument("--grid", action="append", required=True, metavar="KEY=VALUES", help="t_check=0.02,0.05 or e1=0.1:1:10 (repeatable)")
    sweep.add_argument("--run", dest="run_name", help="which run of the scenario to vary [default: its first scaled run]")
    sweep.add_argument("--metric", default="max_error_2nd_half", choices=["max_error_2nd_half", "max_error", "rms_error"], help="error axis of the Pareto front")
    sweep.add_argument("--out", required=True, help="output folder; results.jsonl there is resumed")
    sweep.add_argument("--threads", type=int, default=0, help="worker threads (0: all cores)")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    backends.add_arguments(sweep)
    tune.add_parser(sub)
    return parser


def _compare(args: argparse.Namespace) -> int:
    from trajscale import compare

    compare.run(args.out, threads=args.threads, progress=not args.no_progress)
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from trajscale import sweep

    grid = sweep.parse_grid(args.grid)
    backend = backends.from_args(args)
    sweep.run(args.scenario, grid, args.out, run_name=args.run_name, metric=args.metric, progress=not args.no_progress, backend=backend)
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from trajscale import reproduce

    reproduce.run(args.out, figures=not args.no_figures)
    return 0


def _run(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from trajscale import scenario
    from trajscale.reproduce import format_table, write_atomically
    from trajscale.simulation import simulate_scenario

    loaded = scenario.load(args.scenario)
    traces = simulate_scenario(loaded)
    summary = {name: trace.summary for name, trace in traces.items()}
    with write_atomically(Path(args.out)) as tmp:
        for name, trace in traces.items():
            trace.to_csv(tmp / f"{name}.csv")
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(format_table({loaded.name: summary}))
    print(f"\nwrote {args.out}/")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``trajscale`` script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.version:
        from trajscale import __version__

        print(__version__)
        return 0
    handlers = {"reproduce": _reproduce, "run": _run, "compare": _compare, "sweep": _sweep, "tune": tune.main}
    if args.command not in handlers:
        parser.print_help()
        return 0 if args.command is None else 2
    try:
        return handlers[args.command](args)
    except ValueError as err:  # trajscale's errors are ValueErrors that name the field
        print(f"trajscale {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
