//! The one place where core errors become Python exceptions (each carries a `field` attribute).

use std::sync::Mutex;

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use trajscale::Error;

create_exception!(trajscale._core, TrajscaleError, PyValueError, "Base class of trajscale's errors (a ValueError).");
create_exception!(trajscale._core, ConfigError, TrajscaleError, "A configuration value is invalid; `field` names it.");
create_exception!(
    trajscale._core,
    ShapeError,
    TrajscaleError,
    "An array has the wrong length or shape; `field` names it."
);
create_exception!(trajscale._core, NonFiniteError, TrajscaleError, "An input that must be finite is NaN or infinite.");
create_exception!(
    trajscale._core,
    CallbackError,
    TrajscaleError,
    "A Python path object or task map raised; `field` names the call, `__cause__` is its exception."
);

/// Converts a core error into the matching Python exception, with `field` set (an interrupted
/// run is Python's own `KeyboardInterrupt`, the usual outcome of Ctrl-C).
pub fn to_py(err: Error) -> PyErr {
    let message = err.to_string();
    let field = err.field();
    let py_err = match err {
        Error::Interrupted { .. } => return PyKeyboardInterrupt::new_err(message),
        Error::SizeMismatch { .. } => ShapeError::new_err(message),
        Error::NonFinite { .. } => NonFiniteError::new_err(message),
        _ => ConfigError::new_err(message),
    };
    Python::attach(|py| {
        let _ = py_err.value(py).setattr("field", field);
    });
    py_err
}

/// A [`ShapeError`] for an array checked on the Python side of the binding, with `field` set.
pub fn shape_error(field: &str, message: String) -> PyErr {
    let err = ShapeError::new_err(message);
    Python::attach(|py| {
        let _ = err.value(py).setattr("field", field);
    });
    err
}

/// A [`ConfigError`] naming a key known only at run time (a keyword argument, a file key).
pub fn config_error_at(field: &str, message: impl Into<String>) -> PyErr {
    let err = ConfigError::new_err(format!("`{field}`: {}", message.into()));
    Python::attach(|py| {
        let _ = err.value(py).setattr("field", field);
    });
    err
}

/// A [`ConfigError`] for a field checked on the Python side of the binding.
pub fn config_error(field: &'static str, reason: impl Into<String>) -> PyErr {
    to_py(Error::InvalidConfig { field, reason: reason.into() })
}

/// A failed call of user code: an `Exception` becomes a [`CallbackError`] naming `field` (the
/// original chained as its cause); `KeyboardInterrupt`, `SystemExit` and the like pass unchanged.
pub fn callback_error(py: Python<'_>, err: PyErr, field: &'static str, context: String) -> PyErr {
    if !err.is_instance_of::<PyException>(py) {
        return err;
    }
    let wrapped = CallbackError::new_err(format!("`{field}` {context}: {err}"));
    let _ = wrapped.value(py).setattr("field", field);
    wrapped.set_cause(py, Some(err));
    wrapped
}

/// The error of an object used by two threads at once (or re-entered from its own callback).
pub fn busy(class: &str) -> PyErr {
    PyRuntimeError::new_err(format!(
        "this {class} is in use by another call (another thread, or its own path or task map calling it): \
         a {class} may be used by one thread at a time; give each thread its own"
    ))
}

/// The first error of a Python callback called from inside the core (which cannot return it),
/// raised by the binding once the core call returns; later callbacks are skipped until then.
#[derive(Default)]
pub struct Pending(Mutex<Option<PyErr>>);

impl Pending {
    /// Keeps `err` unless an earlier error is kept.
    pub fn store(&self, err: PyErr) {
        let mut slot = self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        slot.get_or_insert(err);
    }

    /// Whether an error waits to be raised.
    pub fn is_set(&self) -> bool {
        self.0.lock().map_or(true, |slot| slot.is_some())
    }

    /// Raises the kept error, if any.
    pub fn raise(&self) -> PyResult<()> {
        let mut slot = self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        slot.take().map_or(Ok(()), Err)
    }
}

/// Result alias for binding code.
pub trait IntoPyResult<T> {
    /// Maps the core error into a Python exception.
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for trajscale::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TrajscaleError", py.get_type::<TrajscaleError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("CallbackError", py.get_type::<CallbackError>())?;
    Ok(())
}
