"""Status codes shared with the Rust core and the C ABI (read from the native module)."""

import enum

from trajscale import _core


class Status(enum.IntEnum):
    """What an update reports: the same integers as ``TS_*`` in C and ``trajscale::Status``."""

    WORKING = _core.STATUS_WORKING
    FINISHED = _core.STATUS_FINISHED
    CLOCK_IGNORED = _core.STATUS_CLOCK_IGNORED
