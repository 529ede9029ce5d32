//! The governed, jerk-limited rate on the Python `TimeScaler` and `TrackingScaler`: override,
//! speed caps, pause / resume / stop, progress and the speed-scaling factor
//! (docs/smooth-scaling.md), with `Progress` and `StopReport`.

use std::cell::RefCell;

use pyo3::prelude::*;
use trajscale::{FactorUnit, GovernorState, Hold, Path, RateLimits, ScalerConfig, SpeedCaps, TaskMap};

use crate::convert::vector;
use crate::errors::{config_error, IntoPyResult};
use crate::scaler::{exclusive, shared, TimeScaler};
use crate::tracking::{NativeTaskMap, TrackingScaler};

/// The core scaler for `cfg`, governed when both `rate_accel` [1/s] and `rate_jerk` [1/s²] are
/// given (one alone is an error naming the other).
pub fn build_scaler(
    cfg: ScalerConfig,
    rate_accel: Option<f64>,
    rate_jerk: Option<f64>,
) -> PyResult<trajscale::TimeScaler> {
    match (rate_accel, rate_jerk) {
        (None, None) => trajscale::TimeScaler::new(cfg).py(),
        (Some(accel), Some(jerk)) => trajscale::TimeScaler::with_rate_limits(cfg, RateLimits { accel, jerk }).py(),
        (Some(_), None) => Err(config_error("rate_jerk", "must be given with rate_accel")),
        (None, Some(_)) => Err(config_error("rate_accel", "must be given with rate_jerk")),
    }
}

/// The governed rate's state as `(rate_accel, rate_jerk, caps, rate, accel, override, hold,
/// fallback)` with `hold` 0 running, 1 paused, 2 stopped (for pickling).
pub type GovernorTuple = (f64, f64, Option<Vec<f64>>, f64, f64, f64, u8, Option<f64>);

/// A governed state as a [`GovernorTuple`].
pub fn governor_tuple(g: &GovernorState) -> GovernorTuple {
    let hold = match g.hold {
        Hold::Run => 0,
        Hold::Pause => 1,
        Hold::Stop => 2,
    };
    let caps = g.caps.as_ref().map(|c| c.caps().to_vec());
    (g.limits.accel, g.limits.jerk, caps, g.rate, g.accel, g.speed_override, hold, g.fallback)
}

/// A [`GovernorTuple`] of a motion lasting `duration` [s] as a governed state.
pub fn governor_from(
    (accel_limit, jerk, caps, rate, accel, speed_override, hold, fallback): GovernorTuple,
    duration: f64,
) -> PyResult<GovernorState> {
    let hold = match hold {
        0 => Hold::Run,
        1 => Hold::Pause,
        2 => Hold::Stop,
        _ => return Err(config_error("hold", format!("must be 0, 1 or 2, got {hold}"))),
    };
    let caps = caps.map(|c| SpeedCaps::from_cells(duration, c)).transpose().py()?;
    let limits = RateLimits { accel: accel_limit, jerk };
    Ok(GovernorState { limits, caps, rate, accel, speed_override, hold, fallback })
}

/// Progress of the motion for an execution monitor (after the last update).
#[pyclass(module = "trajscale._core", frozen, get_all)]
pub struct Progress {
    /// Original time `s` [s].
    s: f64,
    /// Fraction of the path done, `s / T_orig` [1].
    fraction: f64,
    /// Rate `ṡ` [1].
    rate: f64,
    /// Remaining time at the current rate [s] (inf at rest, 0 once finished).
    remaining: f64,
    /// Bound on the remaining time [s] whatever the error does (as long as the override is not
    /// lowered and no pause or stop comes; inf while paused, stopped or at override 0).
    remaining_bound: f64,
    /// Paused (at rest or on the way there).
    paused: bool,
    /// Stopped (at rest or on the way there).
    stopped: bool,
    /// `s` has reached `T_orig`.
    finished: bool,
}

#[pymethods]
impl Progress {
    fn __repr__(&self) -> String {
        format!(
            "Progress(s={}, fraction={}, rate={}, remaining={}, remaining_bound={}, paused={}, stopped={}, finished={})",
            self.s,
            self.fraction,
            self.rate,
            self.remaining,
            self.remaining_bound,
            py_bool(self.paused),
            py_bool(self.stopped),
            py_bool(self.finished)
        )
    }
}

fn py_bool(b: bool) -> &'static str {
    if b {
        "True"
    } else {
        "False"
    }
}

impl From<trajscale::Progress> for Progress {
    fn from(p: trajscale::Progress) -> Self {
        Self {
            s: p.s,
            fraction: p.fraction,
            rate: p.rate,
            remaining: p.remaining,
            remaining_bound: p.remaining_bound,
            paused: p.paused,
            stopped: p.stopped,
            finished: p.finished,
        }
    }
}

/// Where a stop brings the motion to rest.
#[pyclass(module = "trajscale._core", frozen, get_all)]
pub struct StopReport {
    /// Clock time [s] at which the rate reaches 0.
    t_rest: f64,
    /// Original time `s` [s] where the reference comes to rest.
    s_rest: f64,
}

#[pymethods]
impl StopReport {
    fn __repr__(&self) -> String {
        format!("StopReport(t_rest={}, s_rest={})", self.t_rest, self.s_rest)
    }
}

impl From<trajscale::StopReport> for StopReport {
    fn from(r: trajscale::StopReport) -> Self {
        Self { t_rest: r.t_rest, s_rest: r.s_rest }
    }
}

fn unit(percent: bool) -> FactorUnit {
    if percent {
        FactorUnit::Percent
    } else {
        FactorUnit::Fraction
    }
}

#[pymethods]
impl TimeScaler {
    /// The rate limits `(rate_accel [1/s], rate_jerk [1/s²])`, or None (the paper's map).
    #[getter]
    fn rate_limits(slf: &Bound<'_, Self>) -> PyResult<Option<(f64, f64)>> {
        Ok(shared(slf)?.inner.rate_limits().map(|l| (l.accel, l.jerk)))
    }

    /// The operator override [1] in [0, 1] (1 without rate limits).
    #[getter]
    fn speed_override(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.speed_override())
    }

    /// Sets the operator override [1] in [0, 1], at any time (needs rate limits).
    fn set_override(slf: &Bound<'_, Self>, factor: f64) -> PyResult<()> {
        exclusive(slf)?.inner.set_override(factor).py()
    }

    /// Installs speed caps given per cell: `ṡ ≤ caps[k]` for `s` in the k-th of `len(caps)` equal
    /// cells of `[0, T_orig]` (array-like, each > 0 or inf; needs rate limits).
    fn set_caps(slf: &Bound<'_, Self>, caps: &Bound<'_, PyAny>) -> PyResult<()> {
        let caps = vector(caps, "caps")?;
        let mut this = exclusive(slf)?;
        let caps = SpeedCaps::from_cells(this.inner.config().duration, caps).py()?;
        this.inner.set_caps(&caps).py()
    }

    /// Brings the rate to 0 along the jerk-limited profile and holds `s` (needs rate limits).
    fn pause(slf: &Bound<'_, Self>) -> PyResult<()> {
        exclusive(slf)?.inner.pause().py()
    }

    /// Returns from a pause to the governed rate (fails after a stop).
    fn resume(slf: &Bound<'_, Self>) -> PyResult<()> {
        exclusive(slf)?.inner.resume().py()
    }

    /// Brakes as fast as the rate limits allow, for good (until `reset`); says when and where
    /// the motion comes to rest.
    fn stop(slf: &Bound<'_, Self>) -> PyResult<StopReport> {
        Ok(exclusive(slf)?.inner.stop().py()?.into())
    }

    /// Progress after the last update.
    fn progress(slf: &Bound<'_, Self>) -> PyResult<Progress> {
        Ok(shared(slf)?.inner.progress().into())
    }

    /// The rate as the speed-scaling factor of `control_msgs/msg/SpeedScalingFactor`: `ṡ`, or
    /// `100·ṡ` with `percent=True`.
    #[pyo3(signature = (percent = false))]
    fn speed_factor(slf: &Bound<'_, Self>, percent: bool) -> PyResult<f64> {
        Ok(shared(slf)?.inner.speed_factor(unit(percent)))
    }
}

/// A Python callable `q -> point` as the tool map of a tool speed cap (called only while the caps
/// are computed); the first failure is kept and raised afterwards.
struct CallableMap<'py> {
    function: Bound<'py, PyAny>,
    dof: usize,
    dim: usize,
    failure: RefCell<Option<PyErr>>,
}

impl TaskMap for CallableMap<'_> {
    fn dof(&self) -> usize {
        self.dof
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        let point: PyResult<Vec<f64>> = self.function.call1((q.to_vec(),)).and_then(|p| p.extract());
        match point {
            Ok(p) if p.len() == out.len() => out.copy_from_slice(&p),
            Ok(p) => {
                let err =
                    config_error("tool_map", format!("returned {} values, expected tool_dim = {}", p.len(), self.dim));
                self.failure.borrow_mut().get_or_insert(err);
                out.fill(f64::NAN);
            }
            Err(err) => {
                self.failure.borrow_mut().get_or_insert(err);
                out.fill(f64::NAN);
            }
        }
    }
}

/// Tool speed caps over `path` through `map`: a `NativeTaskMap`, or a Python callable `q -> point`
/// (then `dim` is needed).
fn tool_caps(
    path: &impl Path,
    map: &Bound<'_, PyAny>,
    dim: Option<usize>,
    v_max: f64,
    cells: usize,
) -> PyResult<SpeedCaps> {
    if let Ok(native) = map.cast::<NativeTaskMap>() {
        return SpeedCaps::tool_speed(path, &*native.get().inner, v_max, cells).py();
    }
    let Some(dim) = dim else {
        return Err(config_error("tool_dim", "a callable tool map needs `tool_dim`"));
    };
    let map = CallableMap { function: map.clone(), dof: path.dof(), dim, failure: RefCell::new(None) };
    let caps = SpeedCaps::tool_speed(path, &map, v_max, cells);
    match map.failure.into_inner() {
        Some(err) => Err(err),
        None => caps.py(),
    }
}

/// Tool angular speed caps over `path` through `map`, a native rotation map
/// (`Multibody.frame_rotation`).
fn angular_caps(path: &impl Path, map: &Bound<'_, PyAny>, w_max: f64, cells: usize) -> PyResult<SpeedCaps> {
    let Ok(native) = map.cast::<NativeTaskMap>() else {
        return Err(config_error("rotation_map", "must be a native rotation map (Multibody.frame_rotation)"));
    };
    SpeedCaps::tool_angular_speed(path, &*native.get().inner, w_max, cells).py()
}

#[pymethods]
impl TrackingScaler {
    /// The operator override [1] in [0, 1] (1 without rate limits).
    #[getter]
    fn speed_override(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.time_scaler(slf.py())?.inner.speed_override())
    }

    /// Sets the operator override [1] in [0, 1], at any time (needs rate limits).
    fn set_override(slf: &Bound<'_, Self>, factor: f64) -> PyResult<()> {
        shared(slf)?.driven_scaler(slf.py())?.inner.set_override(factor).py()
    }

    /// Computes speed caps over the path and installs them (replacing earlier ones): joint
    /// velocity limits `joint_velocity` [joint unit/s] (array-like, `len = dof`; `ṡ ≤ min_i v_i /
    /// |θ_i'(s)|`) and/or a tool speed limit `tool_speed` [task unit/s] through `tool_map` (`ṡ ≤
    /// v / ‖dp/ds‖`) and/or a tool angular speed limit `tool_angular_speed` [rad/s] through
    /// `rotation_map` (`robot.frame_rotation()`), each over `cells` equal cells of the path.
    /// Needs rate limits.
    #[pyo3(signature = (*, joint_velocity = None, tool_speed = None, tool_map = None, tool_dim = None, cells = 1000, tool_angular_speed = None, rotation_map = None))]
    #[allow(clippy::too_many_arguments)]
    fn set_caps(
        slf: &Bound<'_, Self>,
        joint_velocity: Option<&Bound<'_, PyAny>>,
        tool_speed: Option<f64>,
        tool_map: Option<&Bound<'_, PyAny>>,
        tool_dim: Option<usize>,
        cells: usize,
        tool_angular_speed: Option<f64>,
        rotation_map: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let joint_velocity = joint_velocity.map(|v| vector(v, "joint_velocity")).transpose()?;
        let this = exclusive(slf)?;
        let path = this.path();
        let joint = joint_velocity.map(|v| SpeedCaps::joint_velocity(path, &v, cells));
        // A Python path that failed while it was sampled.
        this.raise_pending()?;
        let joint = joint.transpose().py()?;
        let tool = match (tool_speed, tool_map) {
            (Some(v), Some(map)) => Some(tool_caps(path, map, tool_dim, v, cells)),
            (Some(_), None) => return Err(config_error("tool_map", "a tool speed cap needs `tool_map`")),
            (None, _) => None,
        };
        this.raise_pending()?;
        let tool = tool.transpose()?;
        let angular = match (tool_angular_speed, rotation_map) {
            (Some(w), Some(map)) => Some(angular_caps(path, map, w, cells)?),
            (Some(_), None) => {
                return Err(config_error("rotation_map", "an angular speed cap needs `rotation_map`"));
            }
            (None, _) => None,
        };
        let mut caps: Option<SpeedCaps> = None;
        for c in [joint, tool, angular].into_iter().flatten() {
            caps = Some(match caps {
                Some(a) => a.min(&c).py()?,
                None => c,
            });
        }
        let Some(caps) = caps else {
            return Err(config_error("caps", "set joint_velocity, tool_speed or tool_angular_speed"));
        };
        this.driven_scaler(slf.py())?.inner.set_caps(&caps).py()
    }

    /// Brings the reference to rest on the path along the jerk-limited profile (needs rate limits).
    fn pause(slf: &Bound<'_, Self>) -> PyResult<()> {
        shared(slf)?.driven_scaler(slf.py())?.inner.pause().py()
    }

    /// Returns from a pause to the governed rate (fails after a stop).
    fn resume(slf: &Bound<'_, Self>) -> PyResult<()> {
        shared(slf)?.driven_scaler(slf.py())?.inner.resume().py()
    }

    /// Brakes as fast as the rate limits allow, for good (until `reset`); says when and where
    /// the reference comes to rest.
    fn stop(slf: &Bound<'_, Self>) -> PyResult<StopReport> {
        Ok(shared(slf)?.driven_scaler(slf.py())?.inner.stop().py()?.into())
    }

    /// Progress after the last update.
    fn progress(slf: &Bound<'_, Self>) -> PyResult<Progress> {
        Ok(shared(slf)?.time_scaler(slf.py())?.inner.progress().into())
    }

    /// The rate as the speed-scaling factor of `control_msgs/msg/SpeedScalingFactor`: `ṡ`, or
    /// `100·ṡ` with `percent=True`.
    #[pyo3(signature = (percent = false))]
    fn speed_factor(slf: &Bound<'_, Self>, percent: bool) -> PyResult<f64> {
        Ok(shared(slf)?.time_scaler(slf.py())?.inner.speed_factor(unit(percent)))
    }
}
