//! Python `TrackingScaler` with its error metrics (`JointError`, `TaskError`) and `Nearest`.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadwriteArray1};
use pyo3::prelude::*;
use trajscale::{ErrorMetric, JointSpace, NearestConfig, Reference, Status, TaskMap, Tick};

use crate::errors::{config_error, IntoPyResult, ShapeError};
use crate::paths::{to_dyn_path, DynPath, Triple};
use crate::scaler::TimeScaler;

/// A task map shared between Python objects (native, allocation-free).
pub type SharedMap = Arc<dyn TaskMap + Send + Sync>;

/// A native task map (e.g. a robot's forward kinematics), usable in `TaskError`.
#[pyclass(module = "trajscale._core", frozen)]
pub struct NativeTaskMap {
    pub inner: SharedMap,
}

#[pymethods]
impl NativeTaskMap {
    /// Number of joints read.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// Dimension of the point.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    /// The point for joint positions `q`.
    fn __call__<'py>(&self, py: Python<'py>, q: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = q.as_slice()?;
        if q.len() != self.inner.dof() {
            return Err(ShapeError::new_err(format!("`q` has length {}, expected {}", q.len(), self.inner.dof())));
        }
        let mut out = vec![0.0; self.inner.dim()];
        self.inner.point(q, &mut out);
        Ok(out.into_pyarray(py))
    }
}

/// Error in joint space: `100·‖q − q_ref‖ / scale` [%].
#[pyclass(module = "trajscale._core", frozen)]
pub struct JointError {
    scale: f64,
}

#[pymethods]
impl JointError {
    #[new]
    fn new(scale: f64) -> PyResult<Self> {
        ErrorMetric::new(JointSpace { dof: 1 }, scale).py()?;
        Ok(Self { scale })
    }
    /// Length scale [joint units].
    #[getter]
    fn scale(&self) -> f64 {
        self.scale
    }
}

/// Error in task space: `100·‖map(q) − map(q_ref)‖ / scale` [%]. `map` is a native task map
/// (e.g. `trajscale.robots.arm_com_map()`) or a Python callable `q -> point` of length `dim`.
#[pyclass(module = "trajscale._core", frozen)]
pub struct TaskError {
    map: Py<PyAny>,
    scale: f64,
    dim: Option<usize>,
}

#[pymethods]
impl TaskError {
    #[new]
    #[pyo3(signature = (map, scale, dim = None))]
    fn new(map: Py<PyAny>, scale: f64, dim: Option<usize>) -> PyResult<Self> {
        ErrorMetric::new(JointSpace { dof: 1 }, scale).py()?;
        Ok(Self { map, scale, dim })
    }
    /// Length scale [task units].
    #[getter]
    fn scale(&self) -> f64 {
        self.scale
    }
}

/// A Python callable used as a task map (slow; for research). Failures give NaN (a large error).
struct CallbackMap {
    function: Py<PyAny>,
    dof: usize,
    dim: usize,
}

impl TaskMap for CallbackMap {
    fn dof(&self) -> usize {
        self.dof
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        let result: PyResult<Vec<f64>> = Python::attach(|py| self.function.bind(py).call1((q.to_vec(),))?.extract());
        match result {
            Ok(p) if p.len() == out.len() => out.copy_from_slice(&p),
            _ => out.fill(f64::NAN),
        }
    }
}

/// Shares a native map with the core's generic scaler.
struct SharedTaskMap(SharedMap);

impl TaskMap for SharedTaskMap {
    fn dof(&self) -> usize {
        self.0.dof()
    }
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        self.0.point(q, out)
    }
}

type DynMap = Box<dyn TaskMap + Send + Sync>;

fn to_metric(error: &Bound<'_, PyAny>, dof: usize) -> PyResult<ErrorMetric<DynMap>> {
    if let Ok(joint) = error.cast::<JointError>() {
        return ErrorMetric::new(Box::new(JointSpace { dof }) as DynMap, joint.get().scale).py();
    }
    let Ok(task) = error.cast::<TaskError>() else {
        return Err(config_error("error", "must be a JointError or a TaskError"));
    };
    let task = task.get();
    let map = task.map.bind(error.py());
    let dyn_map: DynMap = match map.cast::<NativeTaskMap>() {
        Ok(native) => Box::new(SharedTaskMap(native.get().inner.clone())),
        Err(_) => {
            let Some(dim) = task.dim else {
                return Err(config_error("dim", "a callable task map needs `dim`"));
            };
            Box::new(CallbackMap { function: task.map.clone_ref(error.py()), dof, dim })
        }
    };
    if dyn_map.dof() != dof {
        return Err(ShapeError::new_err(format!("the task map reads {} joints, the path has {dof}", dyn_map.dof())));
    }
    ErrorMetric::new(dyn_map, task.scale).py()
}

/// Settings of the nearest-point modification (Section V-C): search window `[s_c − back,
/// s_c + ahead]` [s] over a grid of `samples` path points refined locally.
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct Nearest {
    pub inner: NearestConfig,
}

#[pymethods]
impl Nearest {
    #[new]
    #[pyo3(signature = (back = 0.0, ahead = f64::INFINITY, samples = 1000))]
    fn new(back: f64, ahead: f64, samples: usize) -> PyResult<Self> {
        let inner = NearestConfig { back, ahead, samples };
        inner.validate().py()?;
        Ok(Self { inner })
    }
}

/// Path + time scaler + error metric: measured joints in, the reference out, every tick.
#[pyclass(module = "trajscale._core")]
pub struct TrackingScaler {
    pub inner: trajscale::TrackingScaler<DynPath, DynMap>,
    out: Reference,
    last: Option<Tick>,
}

#[pymethods]
impl TrackingScaler {
    #[new]
    #[pyo3(signature = (path, time_scaler, error, *, nearest = None))]
    fn new(
        path: &Bound<'_, PyAny>,
        time_scaler: PyRef<'_, TimeScaler>,
        error: &Bound<'_, PyAny>,
        nearest: Option<PyRef<'_, Nearest>>,
    ) -> PyResult<Self> {
        let path = to_dyn_path(path)?;
        let dof = path.dof();
        let metric = to_metric(error, dof)?;
        let scaler = crate::governor::fresh_copy(&time_scaler.inner);
        let inner = trajscale::TrackingScaler::new(path, scaler, metric, nearest.map(|n| n.inner)).py()?;
        Ok(Self { inner, out: Reference::new(dof), last: None })
    }

    /// Advances to clock time `t` [s] with measured joints `q` (and optionally the measured
    /// task-space `point`); returns `(q_ref, dq_ref, ddq_ref)` for this tick.
    #[pyo3(signature = (t, q, point = None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: PyReadonlyArray1<'py, f64>,
        point: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Triple<'py, PyArray1<f64>>> {
        self.step(t, q.as_slice()?, point.as_ref().map(|p| p.as_slice()).transpose()?)?;
        Ok((
            PyArray1::from_slice(py, &self.out.q),
            PyArray1::from_slice(py, &self.out.dq),
            PyArray1::from_slice(py, &self.out.ddq),
        ))
    }

    /// Like `update`, writing into caller-owned float64 arrays (no allocation per call).
    fn update_into<'py>(
        &mut self,
        t: f64,
        q: PyReadonlyArray1<'py, f64>,
        mut q_ref: PyReadwriteArray1<'py, f64>,
        mut dq_ref: PyReadwriteArray1<'py, f64>,
        mut ddq_ref: PyReadwriteArray1<'py, f64>,
    ) -> PyResult<()> {
        self.step(t, q.as_slice()?, None)?;
        for (field, dst, src) in [
            ("q_ref", &mut q_ref, &self.out.q),
            ("dq_ref", &mut dq_ref, &self.out.dq),
            ("ddq_ref", &mut ddq_ref, &self.out.ddq),
        ] {
            let dst = dst.as_slice_mut()?;
            if dst.len() != src.len() {
                return Err(ShapeError::new_err(format!("`{field}` has length {}, expected {}", dst.len(), src.len())));
            }
            dst.copy_from_slice(src);
        }
        Ok(())
    }

    /// Back to the start of the motion.
    fn reset(&mut self) {
        self.inner.reset();
        self.last = None;
    }

    /// Original time `s` [s] at the last update.
    #[getter]
    fn s(&self) -> f64 {
        self.inner.scaler().s()
    }
    /// Current rate `ds/dt` [1] (0 once finished).
    #[getter]
    fn rate(&self) -> f64 {
        self.inner.scaler().rate()
    }
    /// Offset `b` [s] of the time map.
    #[getter]
    fn offset(&self) -> f64 {
        self.inner.scaler().offset()
    }
    /// Clock time [s] at which the motion ends under the current map.
    #[getter]
    fn travel_time(&self) -> f64 {
        self.inner.scaler().travel_time()
    }
    /// Whether the motion has reached the path's end.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.scaler().finished()
    }
    /// Error [%] measured at the last check (NaN before the first).
    #[getter]
    fn last_error(&self) -> f64 {
        self.inner.last_error()
    }
    /// Whether the last update fired a check.
    #[getter]
    fn checked(&self) -> bool {
        self.last.is_some_and(|t| t.checked)
    }
    /// Warning flag: the last update's clock was ignored (went backwards or not finite).
    #[getter]
    fn clock_ignored(&self) -> bool {
        self.last.is_some_and(|t| t.status == Status::ClockIgnored)
    }
    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.out.q.len()
    }
}

impl TrackingScaler {
    fn step(&mut self, t: f64, q: &[f64], point: Option<&[f64]>) -> PyResult<()> {
        let tick = match point {
            Some(p) => {
                if q.len() != self.out.q.len() {
                    return Err(ShapeError::new_err(format!(
                        "`q` has length {}, expected {}",
                        q.len(),
                        self.out.q.len()
                    )));
                }
                self.inner.update_with_point(t, p, &mut self.out)
            }
            None => self.inner.update(t, q, &mut self.out),
        }
        .py()?;
        self.last = Some(tick);
        Ok(())
    }
}
