"""Append-only journals (a sweep's ``results.jsonl``, a tune's ``study.journal``): one JSON record
per line, so that a process killed mid-write (kill -9, a full disk) leaves at most a cut last
line, which :func:`repair` drops before the next append."""

from __future__ import annotations

import json
import os
from pathlib import Path


def repair(path: str | os.PathLike[str]) -> int:
    """Drops a cut last record of the journal at ``path``: bytes after its last newline, and a
    last line that is not JSON. Returns how many bytes were dropped (0: the journal was whole or
    does not exist). Other lines are left as they are (a bad one is the reader's error)."""
    path = Path(path)
    if not path.is_file():
        return 0
    size = path.stat().st_size
    with open(path, "rb") as f:
        # Only the tail is read: a record is far smaller than this.
        start = max(0, size - (1 << 20))
        f.seek(start)
        tail = f.read()
    keep = start + tail.rfind(b"\n") + 1 if b"\n" in tail else (0 if start == 0 else size)
    lines = tail[: keep - start].splitlines()
    if lines and not _is_json(lines[-1]):
        keep -= len(lines[-1]) + 1
    if keep < size:
        with open(path, "r+b") as f:
            f.truncate(keep)
            f.flush()
            os.fsync(f.fileno())
    return size - keep


def _is_json(line: bytes) -> bool:
    try:
        json.loads(line)
    except ValueError:
        return False
    return True
