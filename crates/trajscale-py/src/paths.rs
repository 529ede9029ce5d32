//! Python path classes: `Quintic`, `Spline`, `Sampled`, and any Python object with
//! `duration`, `dof` and `eval(s)` used as a path.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use trajscale::{Boundary, Path, PiecewisePath};

use crate::errors::{config_error, IntoPyResult};

/// Three arrays `(q, dq, ddq)` handed back to Python.
pub type Triple<'py, A> = (Bound<'py, A>, Bound<'py, A>, Bound<'py, A>);

/// A path shared between Python objects and the scalers built from it.
pub type DynPath = Box<dyn Path + Send + Sync>;

/// Copies a 2-D array into a row-major vector and returns it with its column count.
pub fn rows(array: &PyReadonlyArray2<'_, f64>) -> (Vec<f64>, usize) {
    let view = array.as_array();
    (view.iter().copied().collect(), view.ncols())
}

/// A native path (the common base of `Quintic`, `Spline` and `Sampled`).
#[pyclass(module = "trajscale._core", subclass, frozen)]
#[derive(Clone)]
pub struct NativePath {
    pub inner: PiecewisePath,
}

#[pymethods]
impl NativePath {
    /// Original travel time `T_orig` [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Knot (sample) times [s], starting at 0.
    #[getter]
    fn knots<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.knots())
    }

    /// `(q, dq, ddq)` at original time `s` [s] (clamped to `[0, duration]`).
    fn eval<'py>(&self, py: Python<'py>, s: f64) -> Triple<'py, PyArray1<f64>> {
        let n = self.inner.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.inner.eval(s, &mut q, &mut dq, &mut ddq);
        (q.into_pyarray(py), dq.into_pyarray(py), ddq.into_pyarray(py))
    }

    /// `(Q, dQ, ddQ)`, each `(len(s), dof)`, at every original time in `s` [s].
    fn sample<'py>(&self, py: Python<'py>, s: PyReadonlyArray1<'py, f64>) -> PyResult<Triple<'py, PyArray2<f64>>> {
        let s = s.as_slice()?;
        let n = self.inner.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; s.len() * n], vec![0.0; s.len() * n], vec![0.0; s.len() * n]);
        for (i, &si) in s.iter().enumerate() {
            let r = i * n..(i + 1) * n;
            self.inner.eval(si, &mut q[r.clone()], &mut dq[r.clone()], &mut ddq[r]);
        }
        let shape = [s.len(), n];
        Ok((
            q.into_pyarray(py).reshape(shape)?,
            dq.into_pyarray(py).reshape(shape)?,
            ddq.into_pyarray(py).reshape(shape)?,
        ))
    }

    fn __repr__(&self) -> String {
        format!("<path dof={} duration={} s>", self.inner.dof(), self.inner.duration())
    }
}

/// Rest-to-rest minimum-jerk quintic from `q0` to `q1` over `duration` [s].
#[pyclass(module = "trajscale._core", extends = NativePath, frozen)]
pub struct Quintic;

#[pymethods]
impl Quintic {
    #[new]
    fn new(
        q0: PyReadonlyArray1<'_, f64>,
        q1: PyReadonlyArray1<'_, f64>,
        duration: f64,
    ) -> PyResult<PyClassInitializer<Self>> {
        let inner = PiecewisePath::quintic(q0.as_slice()?, q1.as_slice()?, duration).py()?;
        Ok(PyClassInitializer::from(NativePath { inner }).add_subclass(Quintic))
    }
}

/// C²-continuous cubic spline through `points` `(n, dof)` at `times` `(n,)` [s];
/// `boundary` is `"clamped"` (zero end velocity) or `"natural"` (zero end acceleration).
#[pyclass(module = "trajscale._core", extends = NativePath, frozen)]
pub struct Spline;

#[pymethods]
impl Spline {
    #[new]
    #[pyo3(signature = (times, points, boundary = "clamped"))]
    fn new(
        times: PyReadonlyArray1<'_, f64>,
        points: PyReadonlyArray2<'_, f64>,
        boundary: &str,
    ) -> PyResult<PyClassInitializer<Self>> {
        let boundary = match boundary {
            "clamped" => Boundary::Clamped,
            "natural" => Boundary::Natural,
            other => {
                return Err(config_error("boundary", format!("must be \"clamped\" or \"natural\", got {other:?}")))
            }
        };
        let (flat, dof) = rows(&points);
        let inner = PiecewisePath::spline(times.as_slice()?, &flat, dof, boundary).py()?;
        Ok(PyClassInitializer::from(NativePath { inner }).add_subclass(Spline))
    }
}

/// Path sampled at `s` `(n,)` [s] with `q`, `dq`, `ddq` `(n, dof)`; quintic between samples.
#[pyclass(module = "trajscale._core", extends = NativePath, frozen)]
pub struct Sampled;

#[pymethods]
impl Sampled {
    #[new]
    fn new(
        s: PyReadonlyArray1<'_, f64>,
        q: PyReadonlyArray2<'_, f64>,
        dq: PyReadonlyArray2<'_, f64>,
        ddq: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let (q, dof) = rows(&q);
        let (dq, _) = rows(&dq);
        let (ddq, _) = rows(&ddq);
        let inner = PiecewisePath::sampled(s.as_slice()?, &q, &dq, &ddq, dof).py()?;
        Ok(PyClassInitializer::from(NativePath { inner }).add_subclass(Sampled))
    }
}

/// A Python object used as a path: reads `duration` and `dof` once, calls `eval(s)` for each
/// evaluation (slow: for research, not for a real-time loop). A failing or malformed `eval`
/// yields the last good values (zeros at first), never a panic.
pub struct CallbackPath {
    object: Py<PyAny>,
    dof: usize,
    duration: f64,
}

impl CallbackPath {
    /// Wraps `object`; fails unless it has a positive finite `duration` and a `dof` ≥ 1.
    pub fn new(object: &Bound<'_, PyAny>) -> PyResult<Self> {
        let duration: f64 = object.getattr("duration")?.extract()?;
        let dof: usize = object.getattr("dof")?.extract()?;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(config_error("duration", format!("must be finite and > 0, got {duration}")));
        }
        if dof == 0 {
            return Err(config_error("dof", "must be at least 1"));
        }
        Ok(Self { object: object.clone().unbind(), dof, duration })
    }

    fn call(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) -> PyResult<()> {
        Python::attach(|py| {
            let (a, b, c): (Vec<f64>, Vec<f64>, Vec<f64>) =
                self.object.bind(py).call_method1("eval", (s,))?.extract()?;
            for (out, src) in [(q, a), (dq, b), (ddq, c)] {
                if src.len() != out.len() || src.iter().any(|v| !v.is_finite()) {
                    return Err(config_error("eval", "must return three finite arrays of length dof"));
                }
                out.copy_from_slice(&src);
            }
            Ok(())
        })
    }
}

impl Path for CallbackPath {
    fn dof(&self) -> usize {
        self.dof
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn eval(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, self.duration) };
        if let Err(err) = self.call(s, q, dq, ddq) {
            Python::attach(|py| err.print(py));
        }
    }
}

/// A core path from a native path object or any object with `duration`, `dof`, `eval(s)`.
pub fn to_dyn_path(object: &Bound<'_, PyAny>) -> PyResult<DynPath> {
    match object.cast::<NativePath>() {
        Ok(native) => Ok(Box::new(native.get().inner.clone())),
        Err(_) => Ok(Box::new(CallbackPath::new(object)?)),
    }
}
