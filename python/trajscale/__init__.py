"""trajscale: tracking-error based on-line trajectory time scaling for robot manipulators.

The path's geometry is fixed; its timing ``s = a·t + b`` changes on-line from the measured
tracking error (Szádeczky-Kardoss & Kiss, INES 2006). Times in seconds, errors in percent.
"""

from importlib.metadata import version as _version

from trajscale._core import (
    CallbackError,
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
    SpeedAware,
    Spline,
    StopReport,
    TaskError,
    TimeScaler,
    TrackingScaler,
    TrajscaleError,
)
from trajscale.status import Status
from trajscale import baselines, robots, ros, scenario
from trajscale.scenario import ScenarioError, evaluate
from trajscale.simulation import Trace, simulate, simulate_scenario

__all__ = [
    "CallbackError",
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
    "ScenarioError",
    "SemiConstant",
    "ShapeError",
    "SpeedAware",
    "Spline",
    "Status",
    "StopReport",
    "TaskError",
    "TimeScaler",
    "TrackingScaler",
    "TrajscaleError",
    "Trace",
    "baselines",
    "evaluate",
    "robots",
    "ros",
    "scenario",
    "simulate",
    "simulate_scenario",
]

__version__ = _version("trajscale")  # the installed package's, one source: pyproject.toml
