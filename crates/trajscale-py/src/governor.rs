//! The governed, jerk-limited rate on the Python `TimeScaler` and `TrackingScaler`: override,
//! speed caps, pause / resume / stop, progress and the speed-scaling factor
//! (docs/smooth-scaling.md), with `Progress` and `StopReport`.

use std::cell::RefCell;

use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use trajscale::{FactorUnit, Path, RateLimits, ScalerConfig, SpeedCaps, TaskMap};

use crate::errors::{config_error, IntoPyResult};
use crate::scaler::TimeScaler;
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

/// A scaler like `template` (configuration, rate limits, caps) at the start of the motion.
pub fn fresh_copy(template: &trajscale::TimeScaler) -> trajscale::TimeScaler {
    let mut scaler = template.clone();
    scaler.reset();
    scaler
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
    fn rate_limits(&self) -> Option<(f64, f64)> {
        self.inner.rate_limits().map(|l| (l.accel, l.jerk))
    }

    /// The operator override [1] in [0, 1] (1 without rate limits).
    #[getter]
    fn speed_override(&self) -> f64 {
        self.inner.speed_override()
    }

    /// Sets the operator override [1] in [0, 1], at any time (needs rate limits).
    fn set_override(&mut self, factor: f64) -> PyResult<()> {
        self.inner.set_override(factor).py()
    }

    /// Installs speed caps given per cell: `ṡ ≤ caps[k]` for `s` in the k-th of `len(caps)` equal
    /// cells of `[0, T_orig]` (each > 0 or inf; needs rate limits).
    fn set_caps(&mut self, caps: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let caps = SpeedCaps::from_cells(self.inner.config().duration, caps.as_slice()?.to_vec()).py()?;
        self.inner.set_caps(&caps).py()
    }

    /// Brings the rate to 0 along the jerk-limited profile and holds `s` (needs rate limits).
    fn pause(&mut self) -> PyResult<()> {
        self.inner.pause().py()
    }

    /// Returns from a pause to the governed rate (fails after a stop).
    fn resume(&mut self) -> PyResult<()> {
        self.inner.resume().py()
    }

    /// Brakes as fast as the rate limits allow, for good (until `reset`); says when and where
    /// the motion comes to rest.
    fn stop(&mut self) -> PyResult<StopReport> {
        Ok(self.inner.stop().py()?.into())
    }

    /// Progress after the last update.
    fn progress(&self) -> Progress {
        self.inner.progress().into()
    }

    /// The rate as the speed-scaling factor of `control_msgs/msg/SpeedScalingFactor`: `ṡ`, or
    /// `100·ṡ` with `percent=True`.
    #[pyo3(signature = (percent = false))]
    fn speed_factor(&self, percent: bool) -> f64 {
        self.inner.speed_factor(unit(percent))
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

#[pymethods]
impl TrackingScaler {
    /// The operator override [1] in [0, 1] (1 without rate limits).
    #[getter]
    fn speed_override(&self) -> f64 {
        self.inner.scaler().speed_override()
    }

    /// Sets the operator override [1] in [0, 1], at any time (needs rate limits).
    fn set_override(&mut self, factor: f64) -> PyResult<()> {
        self.inner.set_override(factor).py()
    }

    /// Computes speed caps over the path and installs them (replacing earlier ones): joint
    /// velocity limits `joint_velocity` [joint unit/s] (`ṡ ≤ min_i v_i / |θ_i'(s)|`) and/or a tool
    /// speed limit `tool_speed` [task unit/s] through `tool_map` (`ṡ ≤ v / ‖dp/ds‖`), each over
    /// `cells` equal cells of the path. Needs rate limits.
    #[pyo3(signature = (*, joint_velocity = None, tool_speed = None, tool_map = None, tool_dim = None, cells = 1000))]
    fn set_caps(
        &mut self,
        joint_velocity: Option<PyReadonlyArray1<'_, f64>>,
        tool_speed: Option<f64>,
        tool_map: Option<&Bound<'_, PyAny>>,
        tool_dim: Option<usize>,
        cells: usize,
    ) -> PyResult<()> {
        let path = self.inner.path();
        let joint = match joint_velocity {
            Some(v) => Some(SpeedCaps::joint_velocity(path, v.as_slice()?, cells).py()?),
            None => None,
        };
        let tool = match (tool_speed, tool_map) {
            (Some(v), Some(map)) => Some(tool_caps(path, map, tool_dim, v, cells)?),
            (Some(_), None) => return Err(config_error("tool_map", "a tool speed cap needs `tool_map`")),
            (None, _) => None,
        };
        let caps = match (joint, tool) {
            (Some(j), Some(t)) => j.min(&t).py()?,
            (Some(c), None) | (None, Some(c)) => c,
            (None, None) => return Err(config_error("caps", "set joint_velocity or tool_speed")),
        };
        self.inner.set_caps(&caps).py()
    }

    /// Brings the reference to rest on the path along the jerk-limited profile (needs rate limits).
    fn pause(&mut self) -> PyResult<()> {
        self.inner.pause().py()
    }

    /// Returns from a pause to the governed rate (fails after a stop).
    fn resume(&mut self) -> PyResult<()> {
        self.inner.resume().py()
    }

    /// Brakes as fast as the rate limits allow, for good (until `reset`); says when and where
    /// the reference comes to rest.
    fn stop(&mut self) -> PyResult<StopReport> {
        Ok(self.inner.stop().py()?.into())
    }

    /// Progress after the last update.
    fn progress(&self) -> Progress {
        self.inner.progress().into()
    }

    /// The rate as the speed-scaling factor of `control_msgs/msg/SpeedScalingFactor`: `ṡ`, or
    /// `100·ṡ` with `percent=True`.
    #[pyo3(signature = (percent = false))]
    fn speed_factor(&self, percent: bool) -> f64 {
        self.inner.speed_factor(unit(percent))
    }
}
