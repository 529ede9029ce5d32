"""One process per output folder: an exclusive ``flock`` on a lock file inside it, held while a
``sweep`` or ``tune`` writes there. The kernel releases it when the process ends, however it
ends, so a killed run never leaves the folder locked."""

from __future__ import annotations

import fcntl
import os
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from trajscale.output import OutputError

#: The lock file inside a folder in use (it stays; only the lock on it matters).
LOCK = ".trajscale-lock"


@contextmanager
def folder_lock(folder: str | os.PathLike[str], command: str) -> Iterator[None]:
    """Holds the folder's lock for the ``with`` block; an :class:`OutputError` naming the folder
    and the process holding it if another process has it."""
    path = Path(folder) / LOCK
    fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode("ascii", errors="replace").strip() or "another process"
            raise OutputError(f"{folder}: is in use by {holder}; wait for it to finish or use another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"trajscale {command} (pid {os.getpid()})\n".encode(), 0)
        yield
    finally:
        os.close(fd)
