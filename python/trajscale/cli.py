"""The ``trajscale`` command line: subcommands for the project's jobs."""

from __future__ import annotations

import argparse
import sys


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(prog="trajscale", description=__doc__)
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command")
    demo = sub.add_parser("demo", help="scale a quintic motion against a synthetic error and print the timing")
    demo.add_argument("--duration", type=float, default=2.0, help="original travel time [s]")
    return parser


def _demo(args: argparse.Namespace) -> int:
    from trajscale import demo

    demo.run(duration=args.duration)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``trajscale`` script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.version:
        from trajscale import __version__

        print(__version__)
        return 0
    handlers = {"demo": _demo}
    if args.command not in handlers:
        parser.print_help()
        return 0 if args.command is None else 2
    return handlers[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
