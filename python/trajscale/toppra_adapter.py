"""Adapter to toppra: a trajscale path as toppra's geometric path, and the time-optimal
parameterization under joint torque limits with the robot's inverse dynamics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajscale._core import ConfigError, Sampled
from trajscale.extras import require


def _geometric_path(path):
    """The trajscale path as a ``toppra.interpolator.AbstractGeometricPath``."""
    from toppra.interpolator import AbstractGeometricPath

    class TrajscalePath(AbstractGeometricPath):
        def __call__(self, ss, order=0):
            scalar = np.ndim(ss) == 0
            values = path.sample(np.atleast_1d(np.asarray(ss, dtype=float)))[order]
            return values[0] if scalar else values

        @property
        def dof(self):
            return path.dof

        @property
        def path_interval(self):
            return np.array([0.0, path.duration])

    return TrajscalePath()


@dataclass
class ToppraResult:
    """A time-optimal retiming: its travel time [s], the retimed path, and the torque limits it
    was computed for after the safety iterations [N, N·m]."""

    duration: float
    path: Sampled
    limits_used: np.ndarray


def time_optimal(robot, path, torque_limits, *, gridpoints: int = 400, samples: int = 2001, iterations: int = 5) -> ToppraResult:
    """TOPP-RA's time-optimal timing of ``path`` for ``robot`` under ``|τ| ≤ torque_limits``.

    toppra's torque constraint is ``τ = a·s̈ + b·ṡ² + c``; terms linear in ``ṡ`` (the gas
    spring's damping) do not fit that form and are only exact at ``ṡ = 1``. So the result is
    checked with the robot's exact inverse dynamics at every sample, and where it exceeds a
    limit the limits given to toppra shrink by the excess and it runs again.
    """
    toppra = require("toppra", "toppra", "the TOPP-RA baseline (timing = \"toppra\")")
    import toppra.algorithm as algorithm
    import toppra.constraint as constraint

    toppra.setup_logging("WARNING") if hasattr(toppra, "setup_logging") else None
    limits = np.asarray(torque_limits, dtype=float)
    if limits.shape != (path.dof,) or not np.all(limits > 0):
        raise ConfigError(f"`torque_limits` must be {path.dof} positive numbers, got {torque_limits!r}")
    geometric = _geometric_path(path)
    grid = np.linspace(0.0, path.duration, gridpoints)
    used = limits.copy()
    for _ in range(iterations):
        torque = constraint.JointTorqueConstraint(
            lambda q, v, a: robot.inverse_dynamics(np.asarray(q, float), np.asarray(v, float), np.asarray(a, float)),
            np.column_stack([-used, used]),
            np.zeros(path.dof),
            discretization_scheme=constraint.DiscretizationType.Interpolation,
        )
        solver = algorithm.TOPPRA([torque], geometric, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        trajectory = solver.compute_trajectory(0.0, 0.0)
        if trajectory is None:
            raise ConfigError("`torque_limits` admit no motion along the path (toppra found no solution)")
        t = np.linspace(0.0, trajectory.duration, samples)
        q, dq, ddq = trajectory(t), trajectory(t, 1), trajectory(t, 2)
        peak = np.max(np.abs([robot.inverse_dynamics(*row) for row in zip(q, dq, ddq)]), axis=0)
        excess = peak / limits
        if np.all(excess <= 1.0 + 1e-9):
            break
        used = used / np.maximum(excess, 1.0) * (1.0 - 1e-4)
    return ToppraResult(float(trajectory.duration), Sampled(t, q, dq, ddq), used)
