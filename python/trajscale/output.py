"""Output folders: written completely or not at all, never over a user's files.

A folder trajscale writes holds a marker file (:data:`MARKER`). ``--out`` may replace an existing
folder only if it holds the marker, is empty, or ``force`` is given; a file there, ``.``, ``''``,
``/``, the working folder or one above it are refused. The new content is written into a hidden
sibling (``.NAME.partial-PID``) and renamed into place at the end; any exception, Ctrl-C or
SIGTERM (see :func:`terminate_as_exit`) removes it, and partial folders of processes that no
longer exist are removed too. Folders and files get the user's umask.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import tempfile
from pathlib import Path
from typing import Any

#: The file that marks a folder as trajscale's output.
MARKER = ".trajscale-output"


class OutputError(ValueError):
    """An output folder cannot be written; the message names it."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_target(out: str | os.PathLike[str], *, force: bool = False, resume: bool = False) -> Path:
    """Refuses an output path that is not safe to replace (or, with ``resume``, to add to)."""
    text = os.fspath(out)
    if text.strip() == "":
        raise OutputError("--out '': give a folder name")
    path = Path(text)
    resolved = path.resolve()
    cwd = Path.cwd().resolve()
    if resolved == Path(resolved.anchor) or resolved == cwd or resolved in cwd.parents:
        raise OutputError(f"--out {text}: refusing to replace {resolved} (the working folder, one above it, or /); give a new folder")
    for parent in path.absolute().parents:
        if parent.exists() and not parent.is_dir():
            raise OutputError(f"{parent}: is a file, not a folder (in --out {text})")
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise OutputError(f"{text}: exists and is not a folder; give another --out")
    if path.is_dir() and not force and any(path.iterdir()) and not (path / MARKER).is_file():
        what = "add to" if resume else "replace"
        raise OutputError(f"{text}: is a folder that trajscale did not write; refusing to {what} it (use --force, or another --out)")
    return path


def mark(folder: Path, command: str) -> None:
    """Writes the marker file into ``folder``."""
    (folder / MARKER).write_text(json.dumps({"command": command}) + "\n")


class AtomicDir:
    """A context manager yielding a temporary sibling folder of ``out`` that replaces ``out`` on
    success; ``out`` is always either the old complete result or the new complete one."""

    def __init__(self, out: str | os.PathLike[str], *, force: bool = False, command: str = "trajscale"):
        self.out = check_target(out, force=force)
        self.command = command

    def __enter__(self) -> Path:
        parent = self.out.parent
        parent.mkdir(parents=True, exist_ok=True)
        _remove_stale(parent, self.out.name)
        self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.partial-{os.getpid()}-", dir=parent))
        os.chmod(self.tmp, 0o777 & ~_umask())
        return self.tmp

    def __exit__(self, kind, value, tb) -> bool:
        if kind is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            return False
        try:
            mark(self.tmp, self.command)
            old = None
            if self.out.exists():
                old = self.out.with_name(f".{self.out.name}.old-{os.getpid()}")
                os.rename(self.out, old)
            os.rename(self.tmp, self.out)
        except BaseException:
            shutil.rmtree(self.tmp, ignore_errors=True)
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return False


def _remove_stale(parent: Path, name: str) -> None:
    """Removes partial and old folders of ``name`` left by processes that no longer run."""
    for prefix in (f".{name}.partial-", f".{name}.old-"):
        for leftover in parent.glob(f"{prefix}*"):
            pid = leftover.name[len(prefix) :].split("-")[0]
            if pid.isdigit() and not _alive(int(pid)):
                shutil.rmtree(leftover, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def open_folder(out: str | os.PathLike[str], *, force: bool = False, command: str = "trajscale") -> Path:
    """An output folder written in place (a resumable sweep): created with the marker if missing,
    reused if it holds the marker."""
    path = check_target(out, force=force, resume=True)
    path.mkdir(parents=True, exist_ok=True)
    if not (path / MARKER).is_file():
        mark(path, command)
    return path


def write_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Writes ``text`` to ``path`` whole or not at all: into a hidden sibling, renamed over
    ``path`` (removed again if anything fails)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def strict(value: Any) -> Any:
    """``value`` with every non-finite float as ``None`` (JSON has no NaN or infinity)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict(v) for v in value]
    return value


def dumps(value: Any, **kwargs: Any) -> str:
    """Strict JSON text (non-finite numbers as ``null``)."""
    return json.dumps(strict(value), allow_nan=False, **kwargs)


class Terminated(BaseException):
    """SIGTERM arrived (see :func:`terminate_as_exit`); like ``KeyboardInterrupt``, not an error."""


def terminate_as_exit() -> None:
    """SIGTERM raises :class:`Terminated` in the main thread, so that ``finally`` blocks and
    :class:`AtomicDir` clean up as on Ctrl-C."""

    def handler(signum, frame):
        raise Terminated()

    signal.signal(signal.SIGTERM, handler)


def add_out_arguments(parser, default: str | None) -> None:
    """``--out`` (required without a default) and ``--force`` on a subcommand's parser."""
    where = f" [default: {default}]" if default else ""
    parser.add_argument("--out", default=default, required=default is None, help=f"output folder, replaced whole at the end{where}")
    parser.add_argument("--force", action="store_true", help="replace --out even if it is not an earlier trajscale output")
