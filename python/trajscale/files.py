"""Reading a user's file: a regular file only (a FIFO, a device or a folder would block or never
end), at most a size limit, as UTF-8 text. The one place the package opens a file it is given."""

from __future__ import annotations

import hashlib
import os
import stat
from pathlib import Path
from typing import Any, Iterable

from trajscale._core import ScenarioError

#: Largest file read [bytes] unless a caller gives another limit.
MAX_BYTES = 64 << 20


class FileError(ValueError):
    """A file cannot be read as text; the message names it and says why, on one line."""


def read_bytes(path: str | os.PathLike[str], *, limit: int = MAX_BYTES, what: str = "file") -> bytes:
    """The bytes of the regular file at ``path`` (at most ``limit``); ``what`` names the kind of
    file in messages. Raises :class:`FileError`."""
    name = os.fspath(path)
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer; the type is checked right after.
        fd = os.open(name, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as err:
        raise FileError(f"{name}: cannot be read: {(err.strerror or str(err)).lower()}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise FileError(f"{name}: is a folder, not a {what}")
        if not stat.S_ISREG(info.st_mode):
            raise FileError(f"{name}: is not a regular file (a FIFO, socket or device), not a {what}")
        if info.st_size > limit:
            raise FileError(f"{name}: is larger than {limit >> 20} MiB, the most trajscale reads")
        chunks, size = [], 0
        while chunk := os.read(fd, 1 << 20):
            chunks.append(chunk)
            size += len(chunk)
            if size > limit:
                raise FileError(f"{name}: is larger than {limit >> 20} MiB, the most trajscale reads")
    finally:
        os.close(fd)
    return b"".join(chunks)


def read_text(path: str | os.PathLike[str], *, limit: int = MAX_BYTES, what: str = "file") -> str:
    """The UTF-8 text of the regular file at ``path`` (at most ``limit`` bytes); ``what`` names the
    kind of file in messages. Raises :class:`FileError`."""
    data = read_bytes(path, limit=limit, what=what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise FileError(f"{os.fspath(path)}: is not UTF-8 text (byte {err.start})") from None


def digest(path: str | os.PathLike[str]) -> str:
    """The SHA-256 of the file at ``path`` (hex), or why it cannot be read (the run that reads it
    then fails with its own message): what a resumed output compares."""
    try:
        return hashlib.sha256(read_bytes(path)).hexdigest()
    except FileError as err:
        return f"unreadable ({str(err).removeprefix(os.fspath(path) + ': ')})"


def inputs(scenario, run: str) -> dict[str, str]:
    """The SHA-256 (:func:`digest`) of each file run ``run`` of ``scenario`` reads besides the
    scenario (its URDF, CSV path, pose CSV), by key path: with the resolved settings, what makes
    a resumed sweep or study the same problem."""
    return {key: digest(path) for key, _, path in scenario.files(run)}


def named(scenario, run: str, rows: Iterable[dict[str, Any]]) -> dict[str, str]:
    """The SHA-256 (:func:`digest`) of each file that run ``run`` reads under some row of
    overrides in ``rows`` (a grid point, a search space's choice) but not as it is, by
    ``key=file`` (the key path and the file as written, ``robot.urdf=b.urdf``). A row whose
    settings are invalid never runs and names no file."""
    own = {(key, path) for key, _, path in scenario.files(run)}
    found: dict[str, Path] = {}
    for row in rows:
        try:
            named_here = scenario.files(run, row)
        except ScenarioError:
            continue
        for key, written, path in named_here:
            if (key, path) not in own:
                found.setdefault(f"{key}={written}", path)
    return {key: digest(path) for key, path in found.items()}


def changed(before: dict[str, str], after: dict[str, str]) -> str:
    """Why a resumed output is refused when the digests of its files differ (:func:`inputs`,
    :func:`named`): the files, by key, whose contents changed since it ran."""
    keys = sorted(k for k in {*before, *after} if before.get(k) != after.get(k))
    return f"the contents of {', '.join(keys) or 'its files'} changed since it ran"
