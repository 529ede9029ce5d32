//! Python `TrackingScaler` with its error metrics (`JointError`, `TaskError`) and `Nearest`.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use trajscale::{
    Error, ErrorMetric, FnMap, Governed, JointSpace, NearestConfig, Path, Reference, SpeedCaps, TaskMap, Tick,
};

use crate::convert::{output, read_into, vector, write, MAX_DOF};
use crate::errors::{callback_error, config_error, shape_error, to_py, IntoPyResult, Pending};
use crate::frozen::frozen_methods;
use crate::governor::governor_methods;
use crate::paths::{core_function, TrackPath, Triple};
use crate::scaler::TimeScaler;
use crate::state::{exclusive, shared, tick_from, tick_tuple, TickTuple};

/// A task map shared between Python objects (native, allocation-free).
pub type SharedMap = Arc<dyn TaskMap + Send + Sync>;

/// A native task map (e.g. a robot's forward kinematics), usable in `TaskError`. Immutable:
/// may be shared between threads.
#[pyclass(module = "trajscale._core", frozen)]
pub struct NativeTaskMap {
    pub inner: SharedMap,
    /// Name of the `_core` function without arguments that builds it (for pickling), if any.
    pub factory: Option<&'static str>,
}

frozen_methods! {
    NativeTaskMap,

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
    /// The point for joint positions `q` (array-like, `len = dof`).
    fn __call__<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut joints = vec![0.0; self.inner.dof()];
        read_into(q, "q", &mut joints)?;
        let mut out = vec![0.0; self.inner.dim()];
        self.inner.point(&joints, &mut out);
        Ok(out.into_pyarray(py))
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let Some(factory) = self.factory else {
            return Err(pyo3::exceptions::PyTypeError::new_err("this native task map cannot be pickled"));
        };
        Ok((core_function(py, factory)?, PyTuple::empty(py)))
    }
}

/// Error in joint space: `100·‖q − q_ref‖ / scale` [%], `scale` > 0 [joint units]. Immutable:
/// may be shared between threads.
#[pyclass(module = "trajscale._core", frozen)]
pub struct JointError {
    scale: f64,
}

frozen_methods! {
    JointError,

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
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        Ok((slf.get_type().into_any(), (slf.get().scale,).into_pyobject(slf.py())?))
    }
}

/// Error in task space: `100·‖map(q) − map(q_ref)‖ / scale` [%], `scale` > 0 [task units].
/// `map` is a native task map (e.g. `trajscale.robots.arm_com_map()`) or a Python callable
/// `q -> point` (`q` a float64 array) returning `dim` (in `1..=65536`) finite values; a
/// callable that raises or returns a wrong shape or NaN makes `update` raise. Immutable: may
/// be shared between threads (a callable map runs on the calling thread).
#[pyclass(module = "trajscale._core", frozen)]
pub struct TaskError {
    map: Py<PyAny>,
    scale: f64,
    dim: Option<usize>,
}

frozen_methods! {
    TaskError,

    #[new]
    #[pyo3(signature = (map, scale, dim = None))]
    fn new(map: &Bound<'_, PyAny>, scale: f64, dim: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        ErrorMetric::new(JointSpace { dof: 1 }, scale).py()?;
        let dim = dim.map(|d| count(d, "dim", 1, MAX_DOF)).transpose()?;
        if let Ok(native) = map.cast::<NativeTaskMap>() {
            let own = native.get().inner.dim();
            if dim.is_some_and(|d| d != own) {
                return Err(to_py(Error::SizeMismatch { field: "dim", expected: own, got: dim.unwrap_or(0) }));
            }
        } else if !map.is_callable() {
            return Err(config_error("map", "must be a NativeTaskMap or a callable q -> point"));
        }
        Ok(Self { map: map.clone().unbind(), scale, dim })
    }
    /// Length scale [task units].
    #[getter]
    fn scale(&self) -> f64 {
        self.scale
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let this = slf.get();
        Ok((slf.get_type().into_any(), (this.map.clone_ref(slf.py()), this.scale, this.dim).into_pyobject(slf.py())?))
    }
}

/// An integer count in `min..=max`, or a `ConfigError` naming `field`.
fn count(obj: &Bound<'_, PyAny>, field: &'static str, min: usize, max: usize) -> PyResult<usize> {
    match obj.extract::<usize>() {
        Ok(n) if (min..=max).contains(&n) => Ok(n),
        _ => Err(config_error(field, format!("must be an integer in {min}..={max}, got {obj}"))),
    }
}

type DynMap = Box<dyn TaskMap + Send + Sync>;

/// A Python callable `q -> point` (the argument `field`) as a task map (slow; for research): a
/// failure is kept in `pending` and raised by the binding once the core returns; NaN counts as a
/// large error until then.
fn callback_map(
    function: Py<PyAny>,
    field: &'static str,
    (dof, dim): (usize, usize),
    pending: &Arc<Pending>,
) -> DynMap {
    let pending = pending.clone();
    let point = move |q: &[f64], out: &mut [f64]| {
        if !pending.is_set() {
            match Python::attach(|py| call_map(py, &function, field, q, out)) {
                Ok(()) => return,
                Err(err) => pending.store(err),
            }
        }
        out.fill(f64::NAN);
    };
    Box::new(FnMap { dof, dim, point })
}

/// `function(q)` into `out`: `dim` finite values, or an error naming `field`.
fn call_map(py: Python<'_>, function: &Py<PyAny>, field: &'static str, q: &[f64], out: &mut [f64]) -> PyResult<()> {
    let result = function.bind(py).call1((PyArray1::from_slice(py, q),));
    let point = result.map_err(|err| callback_error(py, err, field, format!("failed at q = {q:?}")))?;
    read_into(&point, field, out)?;
    match out.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(to_py(Error::NonFinite { field, index })),
        None => Ok(()),
    }
}

/// The metric of `error` for `dof` joints, and whether its map calls Python.
fn to_metric(error: &Bound<'_, PyAny>, dof: usize, pending: &Arc<Pending>) -> PyResult<(ErrorMetric<DynMap>, bool)> {
    if let Ok(joint) = error.cast::<JointError>() {
        return Ok((ErrorMetric::new(Box::new(JointSpace { dof }) as DynMap, joint.get().scale).py()?, false));
    }
    let Ok(task) = error.cast::<TaskError>() else {
        return Err(config_error("error", "must be a JointError or a TaskError"));
    };
    let task = task.get();
    let map = task.map.bind(error.py());
    let (dyn_map, calls_python): (DynMap, bool) = match map.cast::<NativeTaskMap>() {
        Ok(native) => (Box::new(native.get().inner.clone()), false),
        Err(_) => {
            let Some(dim) = task.dim else {
                return Err(config_error("dim", "a callable task map needs `dim`"));
            };
            let function = task.map.clone_ref(error.py());
            (callback_map(function, "map", (dof, dim), pending), true)
        }
    };
    if dyn_map.dof() != dof {
        return Err(shape_error("error", format!("the task map reads {} joints, the path has {dof}", dyn_map.dof())));
    }
    Ok((ErrorMetric::new(dyn_map, task.scale).py()?, calls_python))
}

/// Settings of the nearest-point modification (Section V-C): search window `[s_c − back,
/// s_c + ahead]` [s] (`back` ≥ 0 finite, `ahead` ≥ 0, may be infinite) over a grid of
/// `samples` (in `2..=1000000`) path points, refined locally. Immutable: may be shared
/// between threads.
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct Nearest {
    pub inner: NearestConfig,
}

frozen_methods! {
    Nearest,

    #[new]
    #[pyo3(signature = (back = 0.0, ahead = f64::INFINITY, samples = None))]
    fn new(back: f64, ahead: f64, samples: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let samples = match samples {
            Some(n) => count(n, "samples", 2, NearestConfig::MAX_SAMPLES)?,
            None => NearestConfig::default().samples,
        };
        let inner = NearestConfig { back, ahead, samples };
        inner.validate().py()?;
        Ok(Self { inner })
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let c = slf.get().inner;
        Ok((slf.get_type().into_any(), (c.back, c.ahead, c.samples).into_pyobject(slf.py())?))
    }
}

/// Path + time scaler + error metric: measured joints in, the reference out, every tick.
///
/// `path` is a native path (`Quintic`, `Spline`, `Sampled`: referred to, not copied) or any
/// object with `duration` [s], `dof` (in `1..=65536`) and `eval(s) -> (q, dq, ddq)` (slow; an
/// exception, a wrong shape or NaN there makes `update` raise). The tracker owns its time
/// scaler: it starts from a copy of `time_scaler` (which stays as it was), and its own
/// `time_scaler` property is a snapshot. `error` is a `JointError` or a `TaskError`; `nearest`
/// (a `Nearest`) switches on the nearest-point modification. Mutable: use it from one thread at
/// a time (concurrent use raises `RuntimeError`); pickle and `copy` make an independent tracker
/// in the same state, which resumes exactly.
#[pyclass(module = "trajscale._core")]
pub struct TrackingScaler {
    inner: trajscale::TrackingScaler<TrackPath, DynMap>,
    path: Py<PyAny>,
    error: Py<PyAny>,
    nearest: Option<Py<Nearest>>,
    /// Failures of Python callbacks (`None`: the path and map are native).
    pending: Option<Arc<Pending>>,
    q: Vec<f64>,
    point: Vec<f64>,
    out: Reference,
    last: Option<Tick>,
}

impl TrackingScaler {
    /// Builds the tracker on a copy of `scaler`'s time scaler.
    fn build(
        path: &Bound<'_, PyAny>,
        scaler: &Bound<'_, TimeScaler>,
        error: &Bound<'_, PyAny>,
        nearest: Option<&Bound<'_, Nearest>>,
    ) -> PyResult<Self> {
        let pending = Arc::new(Pending::default());
        let track_path = TrackPath::new(path, &pending)?;
        let dof = track_path.dof();
        let calls_python = track_path.calls_python();
        let (metric, map_calls_python) = to_metric(error, dof, &pending)?;
        let dim = metric.map().dim();
        let start = shared(scaler)?.inner.clone();
        let inner = trajscale::TrackingScaler::new(track_path, start, metric, nearest.map(|n| n.get().inner));
        pending.raise()?; // a Python path or map that failed while the nearest-point grid was built
        Ok(Self {
            inner: inner.py()?,
            path: path.clone().unbind(),
            error: error.clone().unbind(),
            nearest: nearest.map(|n| n.clone().unbind()),
            pending: (calls_python || map_calls_python).then_some(pending),
            q: vec![0.0; dof],
            point: vec![0.0; dim],
            out: Reference::new(dof),
            last: None,
        })
    }

    /// One tick with the inputs already in `self.q` (and `self.point` if `with_point`).
    fn tick(&mut self, t: f64, with_point: bool) -> PyResult<()> {
        let result = if with_point {
            self.inner.update_with_point(t, &self.point, &mut self.out)
        } else {
            self.inner.update(t, &self.q, &mut self.out)
        };
        self.raise_pending()?;
        self.last = Some(result.py()?);
        Ok(())
    }

    /// Raises the first failure of a Python callback since the last tick, if any.
    fn raise_pending(&self) -> PyResult<()> {
        self.pending.as_ref().map_or(Ok(()), |p| p.raise())
    }

    /// A snapshot of the time scaler, as a new `TimeScaler`.
    fn snapshot(&self) -> TimeScaler {
        TimeScaler { inner: self.inner.scaler().clone(), last: self.last }
    }

    /// A new tracker over the same path, metric and settings, continuing from this one's state.
    fn resumed(&self, py: Python<'_>) -> PyResult<Self> {
        let nearest = self.nearest.as_ref().map(|n| n.bind(py));
        let scaler = Bound::new(py, self.snapshot())?;
        let mut copy = Self::build(self.path.bind(py), &scaler, self.error.bind(py), nearest)?;
        copy.inner.restore(self.inner.last_error(), self.inner.last_nearest());
        copy.last = self.last;
        Ok(copy)
    }

    /// The tool task map of a cap: a `NativeTaskMap`, or a Python callable `q -> point` of
    /// dimension `dim` (its failures kept in `pending`).
    fn tool_map(&self, map: &Bound<'_, PyAny>, dim: Option<usize>, pending: &Arc<Pending>) -> PyResult<DynMap> {
        if let Ok(native) = map.cast::<NativeTaskMap>() {
            return Ok(Box::new(native.get().inner.clone()));
        }
        let Some(dim) = dim else {
            return Err(config_error("tool_dim", "a callable tool map needs `tool_dim`"));
        };
        let function = map.clone().unbind();
        Ok(callback_map(function, "tool_map", (self.q.len(), dim), pending))
    }
}

/// Rebuilds a pickled `TrackingScaler` on its (unpickled) parts and resumes its state.
#[pyfunction]
#[pyo3(name = "_restore_tracking", signature = (path, time_scaler, error, nearest, last_error, last_nearest, last))]
#[allow(clippy::too_many_arguments)]
pub fn restore_tracking(
    path: &Bound<'_, PyAny>,
    time_scaler: &Bound<'_, TimeScaler>,
    error: &Bound<'_, PyAny>,
    nearest: Option<&Bound<'_, Nearest>>,
    last_error: f64,
    last_nearest: f64,
    last: Option<TickTuple>,
) -> PyResult<TrackingScaler> {
    let mut tracking = TrackingScaler::build(path, time_scaler, error, nearest)?;
    tracking.inner.restore(last_error, last_nearest);
    tracking.last = last.map(tick_from).transpose()?;
    Ok(tracking)
}

governor_methods! {
    TrackingScaler,

    #[new]
    #[pyo3(signature = (path, time_scaler, error, *, nearest = None))]
    fn new(
        path: &Bound<'_, PyAny>,
        time_scaler: &Bound<'_, TimeScaler>,
        error: &Bound<'_, PyAny>,
        nearest: Option<&Bound<'_, Nearest>>,
    ) -> PyResult<Self> {
        Self::build(path, time_scaler, error, nearest)
    }

    /// Advances to clock time `t` [s] with measured joints `q` (array-like, `len = dof`) and
    /// optionally the measured task-space `point` (`len = dim`, used instead of mapping `q`);
    /// returns new arrays `(q_ref, dq_ref, ddq_ref)` for this tick [unit, unit/s, unit/s²].
    #[pyo3(signature = (t, q, point = None))]
    fn update<'py>(
        slf: &Bound<'py, Self>,
        t: f64,
        q: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Triple<'py, PyArray1<f64>>> {
        let py = slf.py();
        let mut this = exclusive(slf)?;
        let this = &mut *this;
        read_into(q, "q", &mut this.q)?;
        if let Some(p) = point {
            read_into(p, "point", &mut this.point)?;
        }
        this.tick(t, point.is_some())?;
        Ok((
            PyArray1::from_slice(py, &this.out.q),
            PyArray1::from_slice(py, &this.out.dq),
            PyArray1::from_slice(py, &this.out.ddq),
        ))
    }

    /// Like `update`, writing into caller-owned writeable float64 arrays of length `dof` (no
    /// allocation per call). Every argument is checked before the tick: a bad one changes nothing.
    fn update_into<'py>(
        slf: &Bound<'py, Self>,
        t: f64,
        q: &Bound<'py, PyAny>,
        q_ref: &Bound<'py, PyAny>,
        dq_ref: &Bound<'py, PyAny>,
        ddq_ref: &Bound<'py, PyAny>,
    ) -> PyResult<()> {
        let mut this = exclusive(slf)?;
        let this = &mut *this;
        let dof = this.q.len();
        let outputs = [output(q_ref, "q_ref", dof)?, output(dq_ref, "dq_ref", dof)?, output(ddq_ref, "ddq_ref", dof)?];
        read_into(q, "q", &mut this.q)?;
        this.tick(t, false)?;
        for (array, values) in outputs.iter().zip([&this.out.q, &this.out.dq, &this.out.ddq]) {
            write(array, values);
        }
        Ok(())
    }

    /// Computes speed caps over the path and installs them (replacing earlier ones): joint
    /// velocity limits `joint_velocity` [joint unit/s] (array-like, `len = dof`; `ṡ ≤ min_i v_i /
    /// |θ_i'(s)|`) and/or a tool speed limit `tool_speed` [task unit/s] through `tool_map` (`ṡ ≤
    /// v / ‖dp/ds‖`; a `NativeTaskMap` or a callable `q -> point` with `tool_dim`), each over
    /// `cells` equal cells of the path; and/or a tool angular speed limit `tool_angular_speed`
    /// [rad/s] through `rotation_map` (`robot.frame_rotation()`). Needs rate limits.
    #[pyo3(signature = (*, joint_velocity = None, tool_speed = None, tool_map = None, tool_dim = None, cells = 1000, tool_angular_speed = None, rotation_map = None))]
    #[allow(clippy::too_many_arguments)]
    fn set_caps(
        slf: &Bound<'_, Self>,
        joint_velocity: Option<&Bound<'_, PyAny>>,
        tool_speed: Option<f64>,
        tool_map: Option<&Bound<'_, PyAny>>,
        tool_dim: Option<usize>,
        cells: usize,
        tool_angular_speed: Option<f64>,
        rotation_map: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let joint_velocity = joint_velocity.map(|v| vector(v, "joint_velocity")).transpose()?;
        let mut this = exclusive(slf)?;
        let pending = Arc::new(Pending::default());
        let tool = match (tool_speed, tool_map) {
            (Some(v), Some(map)) => Some((this.tool_map(map, tool_dim, &pending)?, v)),
            (Some(_), None) => return Err(config_error("tool_map", "a tool speed cap needs `tool_map`")),
            (None, _) => None,
        };
        let angular = match (tool_angular_speed, rotation_map) {
            (Some(w), Some(map)) => match map.cast::<NativeTaskMap>() {
                Ok(native) => Some((Box::new(native.get().inner.clone()) as DynMap, w)),
                Err(_) => {
                    return Err(config_error("rotation_map", "must be a native rotation map (Multibody.frame_rotation)"))
                }
            },
            (Some(_), None) => return Err(config_error("rotation_map", "an angular speed cap needs `rotation_map`")),
            (None, _) => None,
        };
        let tool = tool.as_ref().map(|(map, v)| (&**map, *v));
        let angular = angular.as_ref().map(|(map, w)| (&**map, *w));
        let caps = SpeedCaps::for_path(this.inner.path(), joint_velocity.as_deref(), tool, angular, cells);
        // A Python path or tool map that failed while it was sampled.
        this.raise_pending()?;
        pending.raise()?;
        this.inner.set_caps(&caps.py()?).py()
    }

    /// A snapshot of the tracker's time scaler (a new `TimeScaler` in its state: changing it
    /// does not change the tracker).
    #[getter]
    fn time_scaler(slf: &Bound<'_, Self>) -> PyResult<TimeScaler> {
        Ok(shared(slf)?.snapshot())
    }
    /// Error [%] measured at the last check (NaN before the first).
    #[getter]
    fn last_error(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.last_error())
    }
    /// Number of joints.
    #[getter]
    fn dof(slf: &Bound<'_, Self>) -> PyResult<usize> {
        Ok(shared(slf)?.q.len())
    }

    /// Pickles the parts (a snapshot of the time scaler with its exact state) and the tracker's
    /// own state.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = shared(slf)?;
        let args = (
            this.path.clone_ref(py),
            Bound::new(py, this.snapshot())?,
            this.error.clone_ref(py),
            this.nearest.as_ref().map(|n| n.clone_ref(py)),
            this.inner.last_error(),
            this.inner.last_nearest(),
            this.last.as_ref().map(tick_tuple),
        );
        Ok((core_function(py, "_restore_tracking")?, args.into_pyobject(py)?))
    }

    /// An independent tracker in the same state, sharing the immutable path and metric.
    fn __copy__(slf: &Bound<'_, Self>) -> PyResult<Self> {
        shared(slf)?.resumed(slf.py())
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let py = slf.py();
        let this = shared(slf)?;
        let scaler = this.inner.scaler();
        let path = this.path.bind(py).get_type().name()?;
        Ok(format!(
            "<TrackingScaler path={path} dof={} s={:.6} rate={:.6} finished={}>",
            this.q.len(),
            scaler.s(),
            scaler.rate(),
            scaler.finished()
        ))
    }
}
