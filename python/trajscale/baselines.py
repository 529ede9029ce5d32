"""The methods a user would otherwise pick: Hollerbach's offline uniform scaling (in Rust) and
the time-optimal parameterization of TOPP-RA (the ``toppra`` library). The torque-limited
on-line method runs inside the Rust simulator (``timing = "torque_limited"``)."""

from __future__ import annotations

import numpy as np

from trajscale import _core
from trajscale.toppra_adapter import ToppraResult, time_optimal

__all__ = ["hollerbach", "toppra", "ToppraResult"]


def hollerbach(robot: _core.PositioningTool, path: _core.NativePath, torque_limits, *, samples: int = 20001) -> tuple[float, _core.Sampled]:
    """Hollerbach (1984): the largest constant rate ``c`` such that the motion ``s = c·t`` keeps
    ``|τ| ≤ torque_limits`` [N, N·m] everywhere on ``path`` for ``robot``'s model, solved
    exactly at each of ``samples`` points from ``τ(c) = c²·τ_a + c·τ_v + τ_0``; and the retimed path
    (travel time ``T_orig / c``)."""
    return _core.hollerbach(robot, path, np.asarray(torque_limits, dtype=float), samples)


def toppra(robot: _core.PositioningTool, path: _core.NativePath, torque_limits, **kwargs) -> ToppraResult:
    """The time-optimal timing of ``path`` under ``|τ| ≤ torque_limits`` with TOPP-RA; see
    :func:`trajscale.toppra_adapter.time_optimal`."""
    return time_optimal(robot, path, torque_limits, **kwargs)
