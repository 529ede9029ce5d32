//! The one place where core errors become Python exceptions (each carries a `field` attribute).

use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use trajscale::Error;

create_exception!(_core, TrajscaleError, PyValueError, "Base class of trajscale's errors (a ValueError).");
create_exception!(_core, ConfigError, TrajscaleError, "A configuration value is invalid; `field` names it.");
create_exception!(_core, ShapeError, TrajscaleError, "An array has the wrong length or shape; `field` names it.");
create_exception!(_core, NonFiniteError, TrajscaleError, "An input that must be finite is NaN or infinite.");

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

/// A [`ConfigError`] for a field checked on the Python side of the binding.
pub fn config_error(field: &'static str, reason: impl Into<String>) -> PyErr {
    to_py(Error::InvalidConfig { field, reason: reason.into() })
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
    Ok(())
}
