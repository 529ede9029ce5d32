"""The ``trajscale`` command line: each subcommand registers itself from its own module.

A user's mistake (a bad scenario, a file that cannot be read or written, a bad option) ends with
one line naming the file and what is wrong and exit status 2; Ctrl-C or SIGTERM end with status
130 or 143 and leave no partial output. A traceback means a bug.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

#: Modules that each register one subcommand with ``add_parser(sub)``.
COMMANDS = ("reproduce", "run", "compare", "sweep", "tune", "robots")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    import importlib

    parser = argparse.ArgumentParser(prog="trajscale", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command")
    for name in COMMANDS:
        importlib.import_module(f"trajscale.{name}").add_parser(sub)
    return parser


def _os_error(err: OSError) -> str:
    where = err.filename if err.filename is not None else ""
    what = (err.strerror or str(err)).lower()
    return f"{where}: {what}" if where else what


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``trajscale`` script."""
    from trajscale.output import Terminated, terminate_as_exit

    terminate_as_exit()
    name = "trajscale"
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.version:
            from trajscale import __version__

            print(__version__)
            return 0
        if args.command is None:
            parser.print_help()
            return 0
        name = f"trajscale {args.command}"
        # A warning is one line naming the command, as an error is.
        warnings.formatwarning = lambda message, category, *_: f"{name}: warning: {message}\n"
        status = args.func(args)
        sys.stdout.flush()  # inside the try: a reader that went away is handled below, not at exit
        return status
    except BrokenPipeError:
        # The reader closed the pipe (`trajscale robots FILE | head`): stop quietly, as Unix tools
        # do, and point stdout at /dev/null so that the interpreter's last flush cannot fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, what a shell reports for a tool the signal ended
    except KeyboardInterrupt:
        print(f"\n{name}: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print(f"\n{name}: interrupted (terminated)", file=sys.stderr)
        return 143
    except ValueError as err:  # trajscale's errors are ValueErrors that name the file and key
        print(f"{name}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"{name}: error: {_os_error(err)}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
