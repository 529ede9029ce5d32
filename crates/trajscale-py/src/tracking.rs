//! Python `TrackingScaler` with its error metrics (`JointError`, `TaskError`) and `Nearest`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use trajscale::{Error, ErrorMetric, JointSpace, NearestConfig, Path, Reference, Status, TaskMap, Tick};

use crate::convert::{output, read_into, write, MAX_DOF};
use crate::errors::{busy, callback_error, config_error, shape_error, to_py, IntoPyResult, Pending};
use crate::paths::{core_function, TrackPath, Triple};
use crate::scaler::{exclusive, shared, tick_from, tick_tuple, TickTuple, TimeScaler};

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
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyDict>) -> Py<Self> {
        slf
    }
}

/// Error in joint space: `100·‖q − q_ref‖ / scale` [%], `scale` > 0 [joint units]. Immutable:
/// may be shared between threads.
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
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        Ok((slf.get_type().into_any(), (slf.get().scale,).into_pyobject(slf.py())?))
    }
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyDict>) -> Py<Self> {
        slf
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

#[pymethods]
impl TaskError {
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
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyDict>) -> Py<Self> {
        slf
    }
}

/// An integer count in `min..=max`, or a `ConfigError` naming `field`.
fn count(obj: &Bound<'_, PyAny>, field: &'static str, min: usize, max: usize) -> PyResult<usize> {
    match obj.extract::<usize>() {
        Ok(n) if (min..=max).contains(&n) => Ok(n),
        _ => Err(config_error(field, format!("must be an integer in {min}..={max}, got {obj}"))),
    }
}

/// A Python callable used as a task map (slow; for research). Its failures are kept in
/// `pending` and raised by the binding.
struct CallbackMap {
    function: Py<PyAny>,
    dof: usize,
    dim: usize,
    pending: Arc<Pending>,
}

impl CallbackMap {
    fn call(&self, py: Python<'_>, q: &[f64], out: &mut [f64]) -> PyResult<()> {
        let result = self.function.bind(py).call1((PyArray1::from_slice(py, q),));
        let point = result.map_err(|err| callback_error(py, err, "map", format!("failed at q = {q:?}")))?;
        read_into(&point, "map", out)?;
        match out.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(to_py(Error::NonFinite { field: "map", index })),
            None => Ok(()),
        }
    }
}

impl TaskMap for CallbackMap {
    fn dof(&self) -> usize {
        self.dof
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        if !self.pending.is_set() {
            match Python::attach(|py| self.call(py, q, out)) {
                Ok(()) => return,
                Err(err) => self.pending.store(err),
            }
        }
        // A failed call is raised once the core returns; NaN counts as a large error until then.
        out.fill(f64::NAN);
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
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.0.distance(a, b)
    }
}

type DynMap = Box<dyn TaskMap + Send + Sync>;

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
        Ok(native) => (Box::new(SharedTaskMap(native.get().inner.clone())), false),
        Err(_) => {
            let Some(dim) = task.dim else {
                return Err(config_error("dim", "a callable task map needs `dim`"));
            };
            let function = task.map.clone_ref(error.py());
            (Box::new(CallbackMap { function, dof, dim, pending: pending.clone() }), true)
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

#[pymethods]
impl Nearest {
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
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyDict>) -> Py<Self> {
        slf
    }
}

/// Source of the tokens that tell which `TrackingScaler` drives a `TimeScaler`.
static NEXT_TOKEN: AtomicU64 = AtomicU64::new(1);

/// Path + time scaler + error metric: measured joints in, the reference out, every tick.
///
/// `path` is a native path (`Quintic`, `Spline`, `Sampled`: referred to, not copied) or any
/// object with `duration` [s], `dof` (in `1..=65536`) and `eval(s) -> (q, dq, ddq)` (slow; an
/// exception, a wrong shape or NaN there makes `update` raise). `time_scaler` is the
/// `TimeScaler` this object drives (not a copy: `time_scaler.rate` is the tracker's rate; a
/// newer `TrackingScaler` given it takes it over, and this one then raises). `error` is a
/// `JointError` or a `TaskError`; `nearest` (a `Nearest`) switches on the nearest-point
/// modification. Mutable: use it from one thread at a time (concurrent use raises
/// `RuntimeError`); pickle and `copy` make an independent tracker in the same state (with its
/// own copy of the time scaler), which resumes exactly.
#[pyclass(module = "trajscale._core")]
pub struct TrackingScaler {
    inner: trajscale::TrackingScaler<TrackPath, DynMap>,
    scaler: Py<TimeScaler>,
    token: u64,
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
    /// Builds the tracker and makes it the driver of `scaler`.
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
        let start = exclusive(scaler)?.inner.clone();
        let inner = trajscale::TrackingScaler::new(track_path, start, metric, nearest.map(|n| n.get().inner));
        pending.raise()?; // a Python path or map that failed while the nearest-point grid was built
        let inner = inner.py()?;
        let token = NEXT_TOKEN.fetch_add(1, Ordering::Relaxed);
        exclusive(scaler)?.driver = token;
        Ok(Self {
            inner,
            scaler: scaler.clone().unbind(),
            token,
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

    /// One tick with the inputs already in `self.q` (and `self.point` if `with_point`): the
    /// shared `TimeScaler`'s state is moved in for the core's update and back out after it.
    fn tick(&mut self, py: Python<'_>, t: f64, with_point: bool) -> PyResult<()> {
        let mut shared_scaler = self.driven_scaler(py)?;
        std::mem::swap(&mut shared_scaler.inner, self.inner.scaler_mut());
        let result = if with_point {
            self.inner.update_with_point(t, &self.point, &mut self.out)
        } else {
            self.inner.update(t, &self.q, &mut self.out)
        };
        std::mem::swap(&mut shared_scaler.inner, self.inner.scaler_mut());
        self.raise_pending()?;
        let tick = result.py()?;
        shared_scaler.last = Some(tick);
        self.last = Some(tick);
        Ok(())
    }

    /// The shared time scaler, borrowed for a change; fails if a newer tracker drives it.
    pub(crate) fn driven_scaler<'py>(&self, py: Python<'py>) -> PyResult<PyRefMut<'py, TimeScaler>> {
        let scaler = self.scaler.bind(py).try_borrow_mut().map_err(|_| busy("TimeScaler"))?;
        if scaler.driver != self.token {
            return Err(config_error(
                "time_scaler",
                "a newer TrackingScaler drives this TimeScaler now; give each TrackingScaler its own",
            ));
        }
        Ok(scaler)
    }

    /// The path.
    pub(crate) fn path(&self) -> &TrackPath {
        self.inner.path()
    }

    /// Raises the first failure of a Python callback since the last tick, if any.
    pub(crate) fn raise_pending(&self) -> PyResult<()> {
        self.pending.as_ref().map_or(Ok(()), |p| p.raise())
    }

    /// The shared time scaler, borrowed for a read.
    pub(crate) fn time_scaler<'py>(&self, py: Python<'py>) -> PyResult<PyRef<'py, TimeScaler>> {
        shared(self.scaler.bind(py))
    }

    /// A new tracker over the same path, metric and settings, continuing from this one's state
    /// with `scaler` (a copy of this one's).
    fn resumed(&self, py: Python<'_>, scaler: &Bound<'_, TimeScaler>) -> PyResult<Self> {
        let nearest = self.nearest.as_ref().map(|n| n.bind(py));
        let mut copy = Self::build(self.path.bind(py), scaler, self.error.bind(py), nearest)?;
        copy.inner.restore(self.inner.last_error(), self.inner.last_nearest());
        copy.last = self.last;
        Ok(copy)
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

#[pymethods]
impl TrackingScaler {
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
        this.tick(py, t, point.is_some())?;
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
        let py = slf.py();
        let mut this = exclusive(slf)?;
        let this = &mut *this;
        let dof = this.q.len();
        let outputs = [output(q_ref, "q_ref", dof)?, output(dq_ref, "dq_ref", dof)?, output(ddq_ref, "ddq_ref", dof)?];
        read_into(q, "q", &mut this.q)?;
        this.tick(py, t, false)?;
        for (array, values) in outputs.iter().zip([&this.out.q, &this.out.dq, &this.out.ddq]) {
            write(array, values);
        }
        Ok(())
    }

    /// Back to the start of the motion (the shared `TimeScaler` too).
    fn reset(slf: &Bound<'_, Self>) -> PyResult<()> {
        let py = slf.py();
        let mut this = exclusive(slf)?;
        let mut scaler = exclusive(this.scaler.bind(py))?;
        scaler.inner.reset();
        scaler.last = None;
        this.inner.restore(f64::NAN, f64::NAN);
        this.last = None;
        Ok(())
    }

    /// The `TimeScaler` this tracker drives (the object given to the constructor).
    #[getter(time_scaler)]
    fn get_time_scaler(slf: &Bound<'_, Self>) -> PyResult<Py<TimeScaler>> {
        Ok(shared(slf)?.scaler.clone_ref(slf.py()))
    }
    /// Original time `s` [s] at the last update.
    #[getter]
    fn s(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.time_scaler(slf.py())?.inner.s())
    }
    /// Current rate `ds/dt` [1] (0 once finished).
    #[getter]
    fn rate(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.time_scaler(slf.py())?.inner.rate())
    }
    /// Offset `b` [s] of the time map.
    #[getter]
    fn offset(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.time_scaler(slf.py())?.inner.offset())
    }
    /// Clock time [s] at which the motion ends under the current map.
    #[getter]
    fn travel_time(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.time_scaler(slf.py())?.inner.travel_time())
    }
    /// Whether the motion has reached the path's end.
    #[getter]
    fn finished(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf)?.time_scaler(slf.py())?.inner.finished())
    }
    /// Error [%] measured at the last check (NaN before the first).
    #[getter]
    fn last_error(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.last_error())
    }
    /// Whether the last update fired a check.
    #[getter]
    fn checked(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf)?.last.is_some_and(|t| t.checked))
    }
    /// Warning flag: the last update's clock was ignored (went backwards or not finite).
    #[getter]
    fn clock_ignored(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf)?.last.is_some_and(|t| t.status == Status::ClockIgnored))
    }
    /// Number of joints.
    #[getter]
    fn dof(slf: &Bound<'_, Self>) -> PyResult<usize> {
        Ok(shared(slf)?.q.len())
    }

    /// Pickles the parts (the time scaler with its exact state) and the tracker's own state.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = shared(slf)?;
        let args = (
            this.path.clone_ref(py),
            this.scaler.clone_ref(py),
            this.error.clone_ref(py),
            this.nearest.as_ref().map(|n| n.clone_ref(py)),
            this.inner.last_error(),
            this.inner.last_nearest(),
            this.last.as_ref().map(tick_tuple),
        );
        Ok((core_function(py, "_restore_tracking")?, args.into_pyobject(py)?))
    }

    /// An independent tracker in the same state, with a copy of the time scaler (one
    /// `TimeScaler` drives one tracker), sharing the immutable path and metric.
    fn __copy__(slf: &Bound<'_, Self>) -> PyResult<Self> {
        let py = slf.py();
        let this = shared(slf)?;
        let scaler = Bound::new(py, this.time_scaler(py)?.duplicate())?;
        this.resumed(py, &scaler)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let py = slf.py();
        let this = shared(slf)?;
        let scaler = this.time_scaler(py)?;
        let path = this.path.bind(py).get_type().name()?;
        Ok(format!(
            "<TrackingScaler path={path} dof={} s={:.6} rate={:.6} finished={}>",
            this.q.len(),
            scaler.inner.s(),
            scaler.inner.rate(),
            scaler.inner.finished()
        ))
    }
}
