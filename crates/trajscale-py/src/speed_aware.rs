//! Python `SpeedAware` (docs/speed-aware.md) and the speed-aware fit's estimate as a dict.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use trajscale::{Policy, SpeedAware as Params, SpeedEstimate};

use crate::errors::IntoPyResult;
use crate::frozen::frozen_methods;

/// Speed-aware policy (docs/speed-aware.md): a recursive least-squares fit, over the checks, of
/// the error's changes against those of the reference's speed `‖θ'(s)‖·ṡ` and acceleration
/// `‖θ''(s)‖·ṡ²`; what the speed does not explain is the static part, which no rate removes.
/// Each check sets the largest rate at which the fit predicts the speed-dependent part within
/// `max(target − static part, speed_error)`.
/// `target` > 0 and `speed_error` > 0 are in the error's unit (e.g. %), `memory` > 0 [s] is the
/// time constant of the fit's forgetting (default: the core's, 1 s). The rate is the policy's own (the scaler's `mode`
/// does not apply), within `[min_rate, max_rate]`. Immutable: may be shared between threads.
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct SpeedAware {
    pub policy: Policy,
}

frozen_methods! {
    SpeedAware,

    #[new]
    #[pyo3(signature = (target, speed_error, memory = None))]
    fn new(target: f64, speed_error: f64, memory: Option<f64>) -> PyResult<Self> {
        let memory = memory.unwrap_or(Params::default().memory);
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

/// The estimate as a dict: `static_error`, `speed_gain`, `accel_gain`, `speed_error`, `budget`.
pub fn estimate_dict<'py>(py: Python<'py>, e: &SpeedEstimate) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("static_error", e.static_error)?;
    out.set_item("speed_gain", e.speed_gain)?;
    out.set_item("accel_gain", e.accel_gain)?;
    out.set_item("speed_error", e.speed_error)?;
    out.set_item("budget", e.budget)?;
    Ok(out)
}
