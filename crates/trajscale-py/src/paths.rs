//! Python path classes: `Quintic`, `Spline`, `Sampled`, and any Python object with
//! `duration`, `dof` and `eval(s)` used as a path.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use trajscale::{Boundary, Error, Path, PiecewisePath};

use crate::convert::{matrix, read_into, vector, zeros, Vector, MAX_DOF, SIGNAL_STRIDE};
use crate::errors::{callback_error, config_error, to_py, IntoPyResult, Pending};
use crate::frozen::frozen_methods;

/// Three arrays `(q, dq, ddq)` handed back to Python.
pub type Triple<'py, A> = (Bound<'py, A>, Bound<'py, A>, Bound<'py, A>);

/// A function of `trajscale._core` by name (the callables `__reduce__` hands to pickle).
pub fn core_function<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import(intern!(py, "trajscale._core"))?.getattr(name)
}

/// A finite `s` [s], or a `NonFiniteError` naming `s`.
fn finite_time(s: f64, index: usize) -> PyResult<f64> {
    if s.is_finite() {
        Ok(s)
    } else {
        Err(to_py(Error::NonFinite { field: "s", index }))
    }
}

/// A native path (the common base of `Quintic`, `Spline` and `Sampled`). Immutable: may be
/// shared between threads and scalers (a `TrackingScaler` refers to it, it does not copy it).
#[pyclass(module = "trajscale._core", subclass, frozen)]
pub struct NativePath {
    pub inner: PiecewisePath,
}

frozen_methods! {
    NativePath,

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

    /// `(q, dq, ddq)` at original time `s` [s] (clamped to `[0, duration]`; NaN is an error).
    fn eval<'py>(&self, py: Python<'py>, s: f64) -> PyResult<Triple<'py, PyArray1<f64>>> {
        let s = finite_time(s, 0)?;
        let n = self.inner.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.inner.eval(s, &mut q, &mut dq, &mut ddq);
        Ok((q.into_pyarray(py), dq.into_pyarray(py), ddq.into_pyarray(py)))
    }

    /// `(Q, dQ, ddQ)`, each `(len(s), dof)`, at every original time in the 1-D array-like `s` [s].
    fn sample<'py>(&self, py: Python<'py>, s: &Bound<'py, PyAny>) -> PyResult<Triple<'py, PyArray2<f64>>> {
        let s = Vector::new(s, "s")?;
        let n = self.inner.dof();
        let len = s.len().saturating_mul(n);
        let (mut q, mut dq, mut ddq) = (zeros(len, "s")?, zeros(len, "s")?, zeros(len, "s")?);
        for i in 0..s.len() {
            if i % SIGNAL_STRIDE == 0 {
                py.check_signals()?;
            }
            let r = i * n..(i + 1) * n;
            self.inner.eval(finite_time(s.get(i), i)?, &mut q[r.clone()], &mut dq[r.clone()], &mut ddq[r]);
        }
        let shape = [s.len(), n];
        Ok((
            q.into_pyarray(py).reshape(shape)?,
            dq.into_pyarray(py).reshape(shape)?,
            ddq.into_pyarray(py).reshape(shape)?,
        ))
    }

    /// Pickles the exact polynomial pieces: the copy evaluates bit for bit like the original.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let path = &slf.get().inner;
        let flat: Vec<f64> = path.coefficients().iter().flatten().copied().collect();
        let kind = slf.get_type().name()?.to_string();
        let args = (kind, path.dof(), PyArray1::from_slice(py, path.knots()), flat.into_pyarray(py));
        Ok((core_function(py, "_restore_path")?, args.into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        format!("<path dof={} duration={} s>", self.inner.dof(), self.inner.duration())
    }
}

/// Rebuilds a pickled native path of class `kind` from its knots [s] and flat coefficients.
#[pyfunction]
#[pyo3(name = "_restore_path")]
pub fn restore_path<'py>(
    py: Python<'py>,
    kind: &str,
    dof: usize,
    knots: &Bound<'py, PyAny>,
    coefficients: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, NativePath>> {
    let flat = vector(coefficients, "coefficients")?;
    let rows = flat.chunks_exact(6).map(|c| [c[0], c[1], c[2], c[3], c[4], c[5]]).collect();
    let base = NativePath { inner: PiecewisePath::from_parts(dof, vector(knots, "knots")?, rows).py()? };
    let object = match kind {
        "Quintic" => Bound::new(py, PyClassInitializer::from(base).add_subclass(Quintic))?.into_super(),
        "Spline" => Bound::new(py, PyClassInitializer::from(base).add_subclass(Spline))?.into_super(),
        "Sampled" => Bound::new(py, PyClassInitializer::from(base).add_subclass(Sampled))?.into_super(),
        "NativePath" => Bound::new(py, base)?,
        other => return Err(config_error("kind", format!("unknown path class {other:?}"))),
    };
    Ok(object)
}

/// Rest-to-rest minimum-jerk quintic from `q0` to `q1` (array-likes, one value per joint, in
/// joint units) over `duration` [s]: zero velocity and acceleration at both ends.
#[pyclass(module = "trajscale._core", extends = NativePath, frozen)]
pub struct Quintic;

#[pymethods]
impl Quintic {
    #[new]
    fn new(q0: &Bound<'_, PyAny>, q1: &Bound<'_, PyAny>, duration: f64) -> PyResult<PyClassInitializer<Self>> {
        let inner = PiecewisePath::quintic(&vector(q0, "q0")?, &vector(q1, "q1")?, duration).py()?;
        Ok(PyClassInitializer::from(NativePath { inner }).add_subclass(Quintic))
    }
}

/// C²-continuous cubic spline through `points` `(n, dof)` [joint units] at increasing `times`
/// `(n,)` [s] (the path's `s` starts at `times[0]`); `boundary` is `"clamped"` (zero end
/// velocity) or `"natural"` (zero end acceleration). Array-likes are accepted.
#[pyclass(module = "trajscale._core", extends = NativePath, frozen)]
pub struct Spline;

#[pymethods]
impl Spline {
    #[new]
    #[pyo3(signature = (times, points, boundary = "clamped"))]
    fn new(times: &Bound<'_, PyAny>, points: &Bound<'_, PyAny>, boundary: &str) -> PyResult<PyClassInitializer<Self>> {
        let boundary = match boundary {
            "clamped" => Boundary::Clamped,
            "natural" => Boundary::Natural,
            other => {
                return Err(config_error("boundary", format!("must be \"clamped\" or \"natural\", got {other:?}")))
            }
        };
        let (flat, _, dof) = matrix(points, "points")?;
        let inner = PiecewisePath::spline(&vector(times, "times")?, &flat, dof, boundary).py()?;
        Ok(PyClassInitializer::from(NativePath { inner }).add_subclass(Spline))
    }
}

/// Path sampled at increasing original times `s` `(n,)` [s] with positions `q`, velocities `dq`
/// [unit/s] and accelerations `ddq` [unit/s²], each `(n, dof)`; the quintic matching both ends
/// between samples. Array-likes are accepted.
#[pyclass(module = "trajscale._core", extends = NativePath, frozen)]
pub struct Sampled;

#[pymethods]
impl Sampled {
    #[new]
    fn new(
        s: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        dq: &Bound<'_, PyAny>,
        ddq: &Bound<'_, PyAny>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let (q, _, dof) = matrix(q, "q")?;
        let (dq, _, _) = matrix(dq, "dq")?;
        let (ddq, _, _) = matrix(ddq, "ddq")?;
        let inner = PiecewisePath::sampled(&vector(s, "s")?, &q, &dq, &ddq, dof).py()?;
        Ok(PyClassInitializer::from(NativePath { inner }).add_subclass(Sampled))
    }
}

/// A Python object used as a path: reads `duration` and `dof` once, calls `eval(s)` for each
/// evaluation (slow: for research, not for a real-time loop). A failing or malformed `eval`
/// (an exception, wrong lengths, NaN) is kept in `pending` and raised by the binding.
pub struct CallbackPath {
    object: Py<PyAny>,
    dof: usize,
    duration: f64,
    pending: Arc<Pending>,
}

impl CallbackPath {
    /// Wraps `object`; fails unless it has a positive finite `duration` [s] and a `dof` in
    /// `1..=MAX_DOF`.
    fn new(object: &Bound<'_, PyAny>, pending: Arc<Pending>) -> PyResult<Self> {
        let duration: f64 =
            object.getattr("duration")?.extract().map_err(|_| config_error("duration", "must be a number [s]"))?;
        let dof: i64 = object.getattr("dof")?.extract().map_err(|_| config_error("dof", "must be an integer"))?;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(config_error("duration", format!("must be finite and > 0, got {duration}")));
        }
        let dof = usize::try_from(dof).ok().filter(|d| (1..=MAX_DOF).contains(d));
        let Some(dof) = dof else {
            return Err(config_error("dof", format!("must be in 1..={MAX_DOF}")));
        };
        Ok(Self { object: object.clone().unbind(), dof, duration, pending })
    }

    fn call(&self, py: Python<'_>, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) -> PyResult<()> {
        let context = || format!("failed at s = {s} s");
        let result = self.object.bind(py).call_method1(intern!(py, "eval"), (s,));
        let result = result.map_err(|err| callback_error(py, err, "eval", context()))?;
        let (a, b, c): (Bound<'_, PyAny>, Bound<'_, PyAny>, Bound<'_, PyAny>) = result
            .extract()
            .map_err(|err| callback_error(py, err, "eval", format!("must return a tuple (q, dq, ddq) at s = {s} s")))?;
        for (field, out, src) in [("eval: q", q, a), ("eval: dq", dq, b), ("eval: ddq", ddq, c)] {
            read_into(&src, field, out)?;
            if let Some(index) = out.iter().position(|v| !v.is_finite()) {
                return Err(to_py(Error::NonFinite { field: "eval", index }));
            }
        }
        Ok(())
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
        if !self.pending.is_set() {
            let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, self.duration) };
            match Python::attach(|py| self.call(py, s, q, dq, ddq)) {
                Ok(()) => return,
                Err(err) => self.pending.store(err),
            }
        }
        // A failed call is raised once the core returns; until then the values are only filler.
        for out in [q, dq, ddq] {
            out.fill(0.0);
        }
    }
}

/// The path a `TrackingScaler` follows: a native path referred to (not copied), or a Python object.
pub enum TrackPath {
    /// A `NativePath` (or subclass) object.
    Native(Py<NativePath>),
    /// Any object with `duration`, `dof`, `eval(s)`.
    Callback(CallbackPath),
}

impl TrackPath {
    /// The path of `object`; a Python object's failures are kept in `pending`.
    pub fn new(object: &Bound<'_, PyAny>, pending: &Arc<Pending>) -> PyResult<Self> {
        match object.cast::<NativePath>() {
            Ok(native) => Ok(Self::Native(native.clone().unbind())),
            Err(_) => Ok(Self::Callback(CallbackPath::new(object, pending.clone())?)),
        }
    }

    /// Whether it calls Python (and may fail).
    pub fn calls_python(&self) -> bool {
        matches!(self, Self::Callback(_))
    }
}

impl Path for TrackPath {
    fn dof(&self) -> usize {
        match self {
            Self::Native(p) => p.get().inner.dof(),
            Self::Callback(p) => p.dof(),
        }
    }
    fn duration(&self) -> f64 {
        match self {
            Self::Native(p) => p.get().inner.duration(),
            Self::Callback(p) => p.duration(),
        }
    }
    fn eval(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        match self {
            Self::Native(p) => p.get().inner.eval(s, q, dq, ddq),
            Self::Callback(p) => p.eval(s, q, dq, ddq),
        }
    }
}
