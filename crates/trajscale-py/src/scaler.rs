//! Python `TimeScaler`, `SemiConstant` and `Hyperbolic`: the scalar-error form of the scaler.

use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use trajscale::{Mode, Policy, ScalerConfig, Status, Tick};

use crate::errors::{IntoPyResult, ShapeError};

/// Semi-constant policy (eq. 19): rate factor `speedup` if `e < e1`, `1` if `e1 ≤ e < e2`,
/// `slowdown` if `e ≥ e2` (errors in %, factors: > 1 faster).
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct SemiConstant {
    pub policy: Policy,
}

#[pymethods]
impl SemiConstant {
    #[new]
    fn new(e1: f64, e2: f64, speedup: f64, slowdown: f64) -> PyResult<Self> {
        let policy = Policy::SemiConstant { e1, e2, speedup, slowdown };
        policy.validate().py()?;
        Ok(Self { policy })
    }

    /// The rate factor for error `e` [%].
    fn factor(&self, e: f64) -> f64 {
        self.policy.factor(e)
    }

    fn __repr__(&self) -> String {
        policy_repr(&self.policy)
    }
}

/// Hyperbolic policy (eq. 21): rate factor `clamp(e_ok / e, min_factor, max_factor)`.
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct Hyperbolic {
    pub policy: Policy,
}

#[pymethods]
impl Hyperbolic {
    #[new]
    fn new(e_ok: f64, min_factor: f64, max_factor: f64) -> PyResult<Self> {
        let policy = Policy::Hyperbolic { e_ok, min_factor, max_factor };
        policy.validate().py()?;
        Ok(Self { policy })
    }

    /// The rate factor for error `e` [%].
    fn factor(&self, e: f64) -> f64 {
        self.policy.factor(e)
    }

    fn __repr__(&self) -> String {
        policy_repr(&self.policy)
    }
}

/// The Python constructor call that builds `policy`.
fn policy_repr(policy: &Policy) -> String {
    match *policy {
        Policy::SemiConstant { e1, e2, speedup, slowdown } => {
            format!("SemiConstant(e1={e1}, e2={e2}, speedup={speedup}, slowdown={slowdown})")
        }
        Policy::Hyperbolic { e_ok, min_factor, max_factor } => {
            format!("Hyperbolic(e_ok={e_ok}, min_factor={min_factor}, max_factor={max_factor})")
        }
    }
}

/// Reads a policy object (`SemiConstant` or `Hyperbolic`).
pub fn extract_policy(policy: &Bound<'_, PyAny>) -> PyResult<Policy> {
    if let Ok(p) = policy.cast::<SemiConstant>() {
        return Ok(p.get().policy);
    }
    if let Ok(p) = policy.cast::<Hyperbolic>() {
        return Ok(p.get().policy);
    }
    Err(crate::errors::config_error("policy", "must be a SemiConstant or a Hyperbolic"))
}

/// The on-line time scaler driven by a scalar tracking error.
#[pyclass(module = "trajscale._core")]
pub struct TimeScaler {
    pub inner: trajscale::TimeScaler,
    pub last: Option<Tick>,
}

#[pymethods]
impl TimeScaler {
    #[new]
    #[pyo3(signature = (duration, t_check, policy, *, mode = "total", initial_check = false, min_rate = 0.05, max_rate = 4.0, rate_slew = None, rate_accel = None, rate_jerk = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        duration: f64,
        t_check: f64,
        policy: &Bound<'_, PyAny>,
        mode: &str,
        initial_check: bool,
        min_rate: f64,
        max_rate: f64,
        rate_slew: Option<f64>,
        rate_accel: Option<f64>,
        rate_jerk: Option<f64>,
    ) -> PyResult<Self> {
        let cfg = ScalerConfig {
            mode: Mode::parse(mode).py()?,
            initial_check,
            min_rate,
            max_rate,
            rate_slew,
            ..ScalerConfig::new(duration, t_check, extract_policy(policy)?)
        };
        Ok(Self { inner: crate::governor::build_scaler(cfg, rate_accel, rate_jerk)?, last: None })
    }

    /// Original time `s` [s] for clock time `t` [s]; `error` [%] is used if a check fires.
    fn update(&mut self, t: f64, error: f64) -> f64 {
        let tick = self.inner.update(t, error);
        self.last = Some(tick);
        tick.s
    }

    /// Runs a whole horizon in Rust: clock times `t` and errors `error` (same length) →
    /// dict of arrays `s`, `rate`, `travel_time`, `checked` (bool), `status` (int).
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        error: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (t, error) = (t.as_slice()?, error.as_slice()?);
        if t.len() != error.len() {
            return Err(ShapeError::new_err(format!("`error` has length {}, expected {}", error.len(), t.len())));
        }
        let n = t.len();
        let (mut s, mut rate, mut travel, mut checked, mut status) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for (&ti, &ei) in t.iter().zip(error) {
            let tick = self.inner.update(ti, ei);
            s.push(tick.s);
            rate.push(tick.rate);
            travel.push(self.inner.travel_time());
            checked.push(tick.checked);
            status.push(tick.status as i32);
            self.last = Some(tick);
        }
        let out = PyDict::new(py);
        out.set_item("s", s.into_pyarray(py))?;
        out.set_item("rate", rate.into_pyarray(py))?;
        out.set_item("travel_time", travel.into_pyarray(py))?;
        out.set_item("checked", checked.into_pyarray(py))?;
        out.set_item("status", status.into_pyarray(py))?;
        Ok(out)
    }

    /// Back to the start of the motion.
    fn reset(&mut self) {
        self.inner.reset();
        self.last = None;
    }

    /// Current rate `ds/dt` [1] (0 once finished).
    #[getter]
    fn rate(&self) -> f64 {
        self.inner.rate()
    }

    /// Offset `b` [s] of the time map `s = a·t + b`.
    #[getter]
    fn offset(&self) -> f64 {
        self.inner.offset()
    }

    /// Clock time [s] at which the motion ends under the current map.
    #[getter]
    fn travel_time(&self) -> f64 {
        self.inner.travel_time()
    }

    /// Whether `s` has reached the path's end.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    /// Original time `s` [s] at the last update.
    #[getter]
    fn s(&self) -> f64 {
        self.inner.s()
    }

    /// Original travel time `T_orig` [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.config().duration
    }

    /// Whether the last update fired a check.
    #[getter]
    fn checked(&self) -> bool {
        self.last.is_some_and(|t| t.checked)
    }

    /// Warning flag: the last update's clock went backwards or was not finite, so it was ignored.
    #[getter]
    fn clock_ignored(&self) -> bool {
        self.last.is_some_and(|t| t.status == Status::ClockIgnored)
    }

    /// Status code of the last update (0 working, 1 finished, 2 clock ignored).
    #[getter]
    fn status(&self) -> i32 {
        self.last.map_or(Status::Working as i32, |t| t.status as i32)
    }

    fn __repr__(&self) -> String {
        format!(
            "<TimeScaler s={:.6} rate={:.6} travel_time={:.6} finished={}>",
            self.inner.s(),
            self.inner.rate(),
            self.inner.travel_time(),
            self.inner.finished()
        )
    }
}
