//! Python `SpeedAware` (docs/speed-aware.md) and the speed-aware fit on `TimeScaler`: its
//! estimate, and its state for pickling.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use trajscale::{Policy, SpeedAware as Params, SpeedAwareState, SpeedEstimate};

use crate::errors::IntoPyResult;
use crate::scaler::{shared, TimeScaler};

/// Speed-aware policy (docs/speed-aware.md): a recursive least-squares fit, over the checks, of
/// the error against the reference's speed `‖θ'(s)‖·ṡ` and acceleration `‖θ''(s)‖·ṡ²`, with an
/// intercept for the part no rate removes; each check sets the largest rate at which the fit
/// predicts the speed-dependent part within `max(target − static part, speed_error)`.
/// `target` > 0 and `speed_error` > 0 are in the error's unit (e.g. %), `memory` > 0 [s] is the
/// time constant of the fit's forgetting. The rate is the policy's own (the scaler's `mode`
/// does not apply), within `[min_rate, max_rate]`. Immutable: may be shared between threads.
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct SpeedAware {
    pub policy: Policy,
}

#[pymethods]
impl SpeedAware {
    #[new]
    #[pyo3(signature = (target, speed_error, memory = Params::default().memory))]
    fn new(target: f64, speed_error: f64, memory: f64) -> PyResult<Self> {
        let policy = Policy::SpeedAware(Params { target, speed_error, memory });
        policy.validate().py()?;
        Ok(Self { policy })
    }

    /// Total error aimed at [error unit].
    #[getter]
    fn target(&self) -> f64 {
        self.params().target
    }

    /// Speed-dependent error always allowed [error unit].
    #[getter]
    fn speed_error(&self) -> f64 {
        self.params().speed_error
    }

    /// Time constant of the fit's forgetting [s].
    #[getter]
    fn memory(&self) -> f64 {
        self.params().memory
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let p = slf.get().params();
        let args = PyTuple::new(slf.py(), [p.target, p.speed_error, p.memory])?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyDict>) -> Py<Self> {
        slf
    }

    fn __repr__(&self) -> String {
        repr(&self.params())
    }
}

impl SpeedAware {
    fn params(&self) -> Params {
        match self.policy {
            Policy::SpeedAware(p) => p,
            _ => Params::default(),
        }
    }
}

/// The Python constructor call that builds the policy `p`.
pub fn repr(p: &Params) -> String {
    format!("SpeedAware(target={}, speed_error={}, memory={})", p.target, p.speed_error, p.memory)
}

/// The fit's state as `(theta, covariance)` (for pickling).
pub type FitTuple = ([f64; 3], [f64; 9]);

/// A fit's state as a [`FitTuple`].
pub fn fit_tuple(s: &SpeedAwareState) -> FitTuple {
    (s.theta, s.covariance)
}

/// A [`FitTuple`] as a fit's state.
pub fn fit_from((theta, covariance): FitTuple) -> SpeedAwareState {
    SpeedAwareState { theta, covariance }
}

/// The estimate as a dict: `static_error`, `speed_gain`, `accel_gain`, `speed_error`, `budget`.
fn estimate_dict<'py>(py: Python<'py>, e: &SpeedEstimate) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("static_error", e.static_error)?;
    out.set_item("speed_gain", e.speed_gain)?;
    out.set_item("accel_gain", e.accel_gain)?;
    out.set_item("speed_error", e.speed_error)?;
    out.set_item("budget", e.budget)?;
    Ok(out)
}

#[pymethods]
impl TimeScaler {
    /// The speed-aware policy's estimate after the last check, a dict: `static_error` (the
    /// part no rate removes), `speed_error` (the part the fit puts on speed at that check),
    /// `budget` (what the speed-dependent part may be) [error unit]; `speed_gain` [error unit
    /// per unit/s] and `accel_gain` [error unit per unit/s²]. `None` before the first check or
    /// for another policy.
    fn estimate<'py>(slf: &Bound<'py, Self>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let estimate = shared(slf)?.inner.estimate();
        estimate.map(|e| estimate_dict(slf.py(), &e)).transpose()
    }
}
