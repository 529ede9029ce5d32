//! numpy in and out: array-likes read as `numpy.asarray(x, dtype=float64)` reads them (lists,
//! integer and float32 arrays, views of any stride), with a copy-free fast path for float64 arrays.

use numpy::npyffi::NPY_ARRAY_WRITEABLE;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyMemoryError, PyTypeError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::Value;

use crate::errors::shape_error;

/// Most joints of a Python path object and most coordinates of a Python task map: a size the
/// user mistypes must be an error, never an allocation that aborts the process.
pub const MAX_DOF: usize = 1 << 16;

/// Elements between two checks for Ctrl-C in loops over user-sized arrays.
pub const SIGNAL_STRIDE: usize = 1 << 16;

/// `numpy.asarray`, looked up once.
fn asarray(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    ASARRAY.import(py, "numpy", "asarray")
}

/// `obj` as a float64 numpy array (the object itself if it is one, else a converted copy).
fn float_array<'py>(obj: &Bound<'py, PyAny>, field: &str) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(array) = obj.cast::<PyArray1<f64>>() {
        return Ok(array.as_untyped().clone());
    }
    let py = obj.py();
    let converted = asarray(py)?.call1((obj, intern!(py, "float64"))).map_err(|err| {
        let wrapped = PyTypeError::new_err(format!("`{field}` must be an array of numbers: {err}"));
        wrapped.set_cause(py, Some(err));
        wrapped
    })?;
    Ok(converted.cast_into::<PyUntypedArray>()?)
}

/// A 1-D float64 array read in place (any stride, unaligned too).
pub struct Vector<'py> {
    /// Keeps the array alive while `data` is read.
    _array: Bound<'py, PyUntypedArray>,
    data: *const u8,
    len: usize,
    stride: isize,
}

impl<'py> Vector<'py> {
    /// The 1-D array-like `obj` (converted if it is not a float64 array), or a typed error.
    pub fn new(obj: &Bound<'py, PyAny>, field: &str) -> PyResult<Self> {
        let array = float_array(obj, field)?;
        let Ok(vector) = array.cast::<PyArray1<f64>>() else {
            return Err(shape_error(field, format!("`{field}` must be 1-D, got shape {:?}", array.shape())));
        };
        let (data, len, stride) = (vector.data() as *const u8, vector.len(), vector.strides()[0]);
        Ok(Self { _array: array, data, len, stride })
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.len
    }

    /// The value at `k` (< `len`).
    pub fn get(&self, k: usize) -> f64 {
        assert!(k < self.len);
        // SAFETY: `k < len` of a float64 array kept alive by `_array`; unaligned and negative
        // strides are read as they are. The GIL is held and nothing in Rust refers to the memory.
        unsafe { self.data.offset(k as isize * self.stride).cast::<f64>().read_unaligned() }
    }

    /// Copies the values into `out` (its length must be `len`; `field` names the input).
    pub fn copy_to(&self, field: &str, out: &mut [f64]) -> PyResult<()> {
        if self.len != out.len() {
            return Err(shape_error(field, format!("`{field}` has length {}, expected {}", self.len, out.len())));
        }
        for (k, value) in out.iter_mut().enumerate() {
            *value = self.get(k);
        }
        Ok(())
    }
}

/// Copies the 1-D array-like `obj` into `out` (its length must be `out.len()`).
pub fn read_into(obj: &Bound<'_, PyAny>, field: &str, out: &mut [f64]) -> PyResult<()> {
    Vector::new(obj, field)?.copy_to(field, out)
}

/// The 1-D array-like `obj` as a vector (any length, allocated fallibly).
pub fn vector(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<f64>> {
    let values = Vector::new(obj, field)?;
    let mut out = zeros(values.len(), field)?;
    values.copy_to(field, &mut out)?;
    Ok(out)
}

/// The 2-D array-like `obj` as row-major values and its shape `(rows, columns)`.
pub fn matrix(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<(Vec<f64>, usize, usize)> {
    let array = float_array(obj, field)?;
    let shape = array.shape().to_vec();
    let [rows, cols] = shape[..] else {
        return Err(shape_error(field, format!("`{field}` must be 2-D, got shape {shape:?}")));
    };
    let mut out = zeros(rows.saturating_mul(cols), field)?;
    for (r, row) in out.chunks_exact_mut(cols.max(1)).enumerate() {
        read_into(&array.get_item(r)?, field, row)?;
    }
    Ok((out, rows, cols))
}

/// Checks that `obj` is a writeable 1-D float64 array of length `len` (an output argument).
pub fn output<'a, 'py>(obj: &'a Bound<'py, PyAny>, field: &str, len: usize) -> PyResult<&'a Bound<'py, PyArray1<f64>>> {
    let Ok(array) = obj.cast::<PyArray1<f64>>() else {
        return Err(PyTypeError::new_err(format!("`{field}` must be a 1-D float64 numpy array (it is written to)")));
    };
    if array.len() != len {
        return Err(shape_error(field, format!("`{field}` has length {}, expected {len}", array.len())));
    }
    // SAFETY: reads the flags field of a live array object.
    let writeable = unsafe { (*array.as_array_ptr()).fields.flags } & NPY_ARRAY_WRITEABLE != 0;
    if !writeable {
        return Err(PyTypeError::new_err(format!("`{field}` is read-only")));
    }
    Ok(array)
}

/// Writes `values` into an array checked by [`output`].
pub fn write(array: &Bound<'_, PyArray1<f64>>, values: &[f64]) {
    let (data, stride) = (array.data() as *mut u8, array.strides()[0]);
    for (k, &value) in values.iter().enumerate().take(array.len()) {
        // SAFETY: `k < len` of a live, writeable float64 array checked by `output`; the GIL is
        // held and the inputs were copied out before any output is written (they may alias).
        unsafe { data.offset(k as isize * stride).cast::<f64>().write_unaligned(value) };
    }
}

/// A zeroed vector of `len` values, or a `MemoryError` naming `field`.
pub fn zeros(len: usize, field: &str) -> PyResult<Vec<f64>> {
    let mut out = reserve(len, field)?;
    out.resize(len, 0.0);
    Ok(out)
}

/// An empty vector with room for `len` values, or a `MemoryError` naming `field`.
pub fn reserve<T>(len: usize, field: &str) -> PyResult<Vec<T>> {
    let mut out = Vec::new();
    out.try_reserve_exact(len)
        .map_err(|_| PyMemoryError::new_err(format!("`{field}`: {len} values cannot be allocated")))?;
    Ok(out)
}

/// Makes numpy's lazily loaded C API, rust-numpy's borrow registry and its vector container
/// ready at import, where a failure is an ImportError. Loaded later, an interrupt pending when an
/// array is first made (after a long call that released the GIL, say) made the loader's Python
/// code raise, and rust-numpy panicked.
pub fn preload(py: Python<'_>) -> PyResult<()> {
    numpy::get_array_module(py)?; // the loader's Python code, fallibly
    let probe = PyArray1::<f64>::zeros(py, 1, false);
    drop(probe.try_readonly()?);
    drop(vec![0.0].into_pyarray(py));
    asarray(py)?;
    Ok(())
}

/// A Python value as a TOML value (`None`: no value), or what it should have been: a number,
/// bool, string, list or dict (of those).
pub fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<Result<Option<Value>, &'static str>> {
    Ok(Ok(Some(if v.is_none() {
        return Ok(Ok(None));
    } else if v.is_instance_of::<PyBool>() {
        Value::Boolean(v.extract()?)
    } else if v.is_instance_of::<PyInt>() {
        Value::Integer(v.extract()?)
    } else if v.is_instance_of::<PyFloat>() {
        Value::Float(v.extract()?)
    } else if v.is_instance_of::<PyString>() {
        Value::String(v.extract()?)
    } else if let Ok(dict) = v.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (key, value) in dict.iter() {
            match toml_value(&value)? {
                Ok(Some(value)) => drop(table.insert(key.extract()?, value)),
                Ok(None) => {}
                Err(what) => return Ok(Err(what)),
            }
        }
        Value::Table(table)
    } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for item in v.try_iter()? {
            match toml_value(&item?)? {
                Ok(value) => items.push(value.unwrap_or(Value::Float(f64::NAN))),
                Err(what) => return Ok(Err(what)),
            }
        }
        Value::Array(items)
    } else if let Ok(f) = v.extract::<f64>() {
        Value::Float(f)
    } else {
        return Ok(Err("a number, bool, string or list"));
    })))
}
