"""trajscale: tracking-error based on-line trajectory time scaling for robot manipulators.

The path's geometry is fixed; its timing ``s = a·t + b`` changes on-line from the measured
tracking error (Szádeczky-Kardoss & Kiss, INES 2006). Times in seconds, errors in percent.
"""

from trajscale._core import (
    ConfigError,
    Hyperbolic,
    JointError,
    NativePath,
    NativeTaskMap,
    Nearest,
    NonFiniteError,
    Progress,
    Quintic,
    Sampled,
    SemiConstant,
    ShapeError,
    Spline,
    StopReport,
    TaskError,
    TimeScaler,
    TrackingScaler,
    TrajscaleError,
)
from trajscale.status import Status
from trajscale import baselines, robots, ros, scenario
from trajscale.simulation import Trace, simulate, simulate_many, simulate_scenario

__all__ = [
    "ConfigError",
    "Hyperbolic",
    "JointError",
    "NativePath",
    "NativeTaskMap",
    "Nearest",
    "NonFiniteError",
    "Progress",
    "Quintic",
    "Sampled",
    "SemiConstant",
    "ShapeError",
    "Spline",
    "Status",
    "StopReport",
    "TaskError",
    "TimeScaler",
    "TrackingScaler",
    "TrajscaleError",
    "Trace",
    "baselines",
    "robots",
    "ros",
    "scenario",
    "simulate",
    "simulate_many",
    "simulate_scenario",
]

__version__ = "0.1.0"
