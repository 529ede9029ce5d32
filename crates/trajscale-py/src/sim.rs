//! Python adapter of `trajscale-scenario`: a loaded scenario, one run's whole trace as numpy
//! columns, many runs' figures of merit in parallel, and Ctrl-C answered while Rust works.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use trajscale::sim::Trace;
use trajscale::{Dynamics, PiecewisePath};
use trajscale_scenario::{self as scenario, Metrics, Prepared, Value};

use crate::errors::ConfigError;
use crate::paths::NativePath;

create_exception!(
    _core,
    ScenarioError,
    ConfigError,
    "A scenario is invalid: `file` names the file, `field` the key path; the message is one line."
);

/// A scenario error as [`ScenarioError`] (or `KeyboardInterrupt` if the run was cancelled).
fn to_py(err: scenario::Error) -> PyErr {
    if err.interrupted {
        return PyKeyboardInterrupt::new_err("interrupted");
    }
    let py_err = ScenarioError::new_err(err.to_string());
    Python::attach(|py| {
        let value = py_err.value(py);
        let _ = value.setattr("field", &err.key);
        let _ = value.setattr("file", &err.file);
    });
    py_err
}

/// Runs `work` without the GIL on a thread of its own while this thread answers signals
/// (Ctrl-C, SIGTERM) every 50 ms: a signal sets `cancel`, which the work checks between runs,
/// and its Python exception is raised once the work has stopped.
fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let mut signal = None;
    let result = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, wait) = mpsc::channel();
            let cancel = &cancel;
            scope.spawn(move || {
                let _ = done.send(work(cancel));
            });
            loop {
                match wait.recv_timeout(Duration::from_millis(50)) {
                    Ok(value) => return Some(value),
                    Err(mpsc::RecvTimeoutError::Disconnected) => return None,
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if signal.is_none() {
                            if let Err(err) = Python::attach(|py| py.check_signals()) {
                                signal = Some(err);
                                cancel.store(true, Ordering::Relaxed);
                            }
                        }
                    }
                }
            }
        })
    });
    match (signal, result) {
        (Some(err), _) => Err(err),
        (None, Some(value)) => Ok(value),
        (None, None) => Err(pyo3::exceptions::PyRuntimeError::new_err("the simulation thread failed")),
    }
}

/// A scenario file, loaded and checked (`trajscale.scenario.load` wraps it).
#[pyclass(module = "trajscale._core", frozen)]
pub struct Scenario {
    inner: scenario::Scenario,
}

#[pymethods]
impl Scenario {
    /// Reads and checks the scenario at `path`; a `ScenarioError` names the file and the key.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        scenario::Scenario::load(&path).map(|inner| Self { inner }).map_err(to_py)
    }

    /// Checks a scenario given as TOML text; `source` names it, relative paths start at `base_dir`.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<memory>", base_dir = "."))]
    fn parse(text: &str, source: &str, base_dir: &str) -> PyResult<Self> {
        scenario::Scenario::parse(text, source, std::path::Path::new(base_dir))
            .map(|inner| Self { inner })
            .map_err(to_py)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Its description.
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// The file it was read from.
    #[getter]
    fn source(&self) -> &str {
        &self.inner.source
    }

    /// The names of its runs, in file order.
    #[getter]
    fn runs(&self) -> Vec<String> {
        self.inner.runs.iter().map(|r| r.name.clone()).collect()
    }

    /// The `[unknowns]` grid: `{"payload": [...], "friction": [...], "limit_scale": [...]}`, only
    /// the unknowns the table lists (kg, N·m·s/rad, 1).
    #[getter]
    fn unknowns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (name, values) in self.inner.unknowns.lists() {
            if !values.is_empty() {
                out.set_item(name, values.to_vec())?;
            }
        }
        Ok(out)
    }

    /// The timing of run `run` (`none`, `error`, `nearest`, `hollerbach`, `torque_limited`, `toppra`).
    fn timing(&self, run: &str) -> PyResult<&'static str> {
        Ok(self.inner.find(run).map_err(to_py)?.timing.name())
    }

    /// The legend of run `run` in figures (its `label`, default its name).
    fn label(&self, run: &str) -> PyResult<String> {
        Ok(self.inner.find(run).map_err(to_py)?.label.clone())
    }

    /// The resolved settings of run `run` as JSON text (every table, defaults filled in).
    fn settings_json(&self, run: &str) -> PyResult<String> {
        let run = self.inner.find(run).map_err(to_py)?;
        serde_json::to_string(&run.settings).map_err(|e| ScenarioError::new_err(e.to_string()))
    }

    /// The files run `run` reads besides the scenario, with `overrides` (a row of
    /// [`Scenario::evaluate`]) applied: `[(key path, file as written, resolved file)]`.
    #[pyo3(signature = (run, overrides = None))]
    fn files(
        &self,
        run: &str,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Vec<(String, String, std::path::PathBuf)>> {
        let row = overrides.map(overrides_of).transpose()?.unwrap_or_default();
        self.inner.files(run, &row).map_err(to_py)
    }

    /// Unit of run `run`'s error: `%`, `mm` or `deg`.
    fn unit(&self, run: &str) -> PyResult<&'static str> {
        Ok(scenario::unit_label(&self.inner.find(run).map_err(to_py)?.settings))
    }

    /// Run `run`'s robot: `(name, dof, nominal torque limits, revolute joints)`.
    fn robot(&self, run: &str) -> PyResult<(String, usize, Vec<f64>, Vec<bool>)> {
        let prepared = self.prepared(run, None)?;
        let r = &prepared.robot;
        let limits = prepared.settings.controller.torque_limits.clone().unwrap_or_else(|| r.torque_limits.clone());
        Ok((r.name.clone(), r.dof, limits, r.revolute.clone()))
    }

    /// Run `run`'s joint path (as a `Sampled`-like native path).
    fn joint_path(&self, run: &str) -> PyResult<NativePath> {
        Ok(NativePath { inner: self.prepared(run, None)?.path().clone() })
    }

    /// The nominal model's inverse dynamics `τ = M(q)·q̈ + h(q, q̇)` [N·m or N] of run `run`'s robot.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        run: &str,
        q: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
        ddq: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let prepared = self.prepared(run, None)?;
        let model = prepared.nominal_model();
        let mut tau = vec![0.0; model.dof()];
        trajscale::inverse_dynamics(&model, q.as_slice()?, dq.as_slice()?, ddq.as_slice()?, &mut tau)
            .map_err(crate::errors::to_py)?;
        Ok(tau.into_pyarray(py))
    }

    /// Simulates run `run` (`offline`: the path a `toppra` timing runs; `overrides`: as a row of
    /// [`Scenario::evaluate`]); returns `(columns, summary)`, the columns numpy arrays (matrices
    /// `(ticks, dof)` / `(ticks, dim)`).
    #[pyo3(signature = (run, offline = None, overrides = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        run: &str,
        offline: Option<PyRef<'py, NativePath>>,
        overrides: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
        let offline = offline.map(|p| p.inner.clone());
        let prepared = match overrides {
            None => self.prepared(run, offline)?,
            Some(row) => {
                let the_run = self.inner.find(run).map_err(to_py)?;
                let mut variants = self.inner.variants(the_run, &[overrides_of(row)?], offline).map_err(to_py)?;
                variants.remove(0).map_err(to_py)?
            }
        };
        let result = interruptible(py, |cancel| {
            let mut trace = Trace::default();
            prepared.simulate_into(&mut trace, cancel).map(|_| {
                let metrics = trace.summary(prepared.settings.sim.dt);
                (trace, metrics)
            })
        })?;
        let (trace, metrics) = result.map_err(to_py)?;
        Ok((trace_dict(py, trace)?, metrics_dict(py, &metrics)?))
    }

    /// Figures of merit of run `run` under every row of `rows` (dicts of overrides: a key path
    /// such as `scaler.t_check` or `plant.payload.mass`, a `[scaler]` key, or `payload`,
    /// `friction`, `limit_scale`; `None` removes a key), on `threads` threads (0: every core;
    /// more are capped). A row whose settings are invalid, or whose run fails, gives
    /// `{"error": message}` (the message names the key). With `durations` (one travel time [s]
    /// per row), each row runs as its equal-time baseline instead: the run's path retimed
    /// uniformly to that duration, no feedback (`stretched`).
    #[pyo3(signature = (run, rows, offline = None, threads = 0, durations = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        run: &str,
        rows: &Bound<'py, PyList>,
        offline: Option<PyRef<'py, NativePath>>,
        threads: usize,
        durations: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyList>> {
        let overrides: Vec<Vec<(String, Option<Value>)>> =
            rows.iter().map(|row| overrides_of(row.cast::<PyDict>()?)).collect::<PyResult<_>>()?;
        let the_run = self.inner.find(run).map_err(to_py)?;
        let offline = offline.map(|p| p.inner.clone());
        let prepared = py
            .detach(|| match &durations {
                Some(d) => self.inner.stretched_variants(the_run, &overrides, d),
                None => self.inner.variants(the_run, &overrides, offline),
            })
            .map_err(to_py)?;
        let results = interruptible(py, |cancel| scenario::simulate_many(&prepared, threads, cancel))?;
        let out = PyList::empty(py);
        for result in results {
            match result {
                Ok(metrics) => out.append(metrics_dict(py, &metrics)?)?,
                Err(err) if err.interrupted => return Err(PyKeyboardInterrupt::new_err("interrupted")),
                Err(err) => {
                    let d = PyDict::new(py);
                    d.set_item("error", err.to_string())?;
                    out.append(d)?;
                }
            }
        }
        Ok(out)
    }

    /// Checks rows of overrides as [`Scenario::evaluate`] would, without running anything; the
    /// first bad row raises `ScenarioError` naming its key. Returns each row's resolved settings
    /// as JSON text.
    fn check<'py>(&self, py: Python<'py>, run: &str, rows: &Bound<'py, PyList>) -> PyResult<Vec<String>> {
        let overrides: Vec<Vec<(String, Option<Value>)>> =
            rows.iter().map(|row| overrides_of(row.cast::<PyDict>()?)).collect::<PyResult<_>>()?;
        let the_run = self.inner.find(run).map_err(to_py)?;
        let prepared = py.detach(|| self.inner.variants(the_run, &overrides, None)).map_err(to_py)?;
        prepared
            .into_iter()
            .map(|p| p.map(|p| serde_json::to_string(&p.settings).unwrap_or_default()).map_err(to_py))
            .collect()
    }

    fn __repr__(&self) -> String {
        format!("<Scenario {:?} from {} ({} runs)>", self.inner.name, self.inner.source, self.inner.runs.len())
    }
}

impl Scenario {
    fn prepared(&self, run: &str, offline: Option<PiecewisePath>) -> PyResult<Prepared> {
        let the_run = self.inner.find(run).map_err(to_py)?;
        self.inner.prepare(the_run, the_run.settings.clone(), offline).map_err(to_py)
    }
}

/// A dict of overrides as key paths and TOML values.
fn overrides_of(row: &Bound<'_, PyDict>) -> PyResult<Vec<(String, Option<Value>)>> {
    row.iter().map(|(k, v)| Ok((k.extract::<String>()?, value_of(&v)?))).collect()
}

fn value_of(v: &Bound<'_, PyAny>) -> PyResult<Option<Value>> {
    crate::convert::toml_value(v)?.map_err(|what| ScenarioError::new_err(format!("an override must be {what}")))
}

/// Columns of a trace as numpy arrays (matrices `(ticks, dof)` / `(ticks, dim)`).
fn trace_dict<'py>(py: Python<'py>, trace: Trace) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let n = trace.len();
    out.set_item("t", trace.t.into_pyarray(py))?;
    out.set_item("s", trace.s.into_pyarray(py))?;
    out.set_item("rate", trace.rate.into_pyarray(py))?;
    out.set_item("travel_time", trace.travel_time.into_pyarray(py))?;
    out.set_item("error", trace.error.into_pyarray(py))?;
    for (key, column, width) in [
        ("q", trace.q, trace.dof),
        ("q_ref", trace.q_ref, trace.dof),
        ("tau", trace.tau, trace.dof),
        ("p", trace.p, trace.dim),
        ("p_ref", trace.p_ref, trace.dim),
    ] {
        out.set_item(key, column.into_pyarray(py).reshape([n, width])?)?;
    }
    out.set_item("saturated", trace.saturated.into_pyarray(py))?;
    out.set_item("static_error", trace.static_error.into_pyarray(py))?;
    out.set_item("speed_error", trace.speed_error.into_pyarray(py))?;
    Ok(out)
}

/// Figures of merit as a dict (a non-finite number is `None`, so that JSON stays strict).
fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let number = |v: f64| v.is_finite().then_some(v);
    out.set_item("travel_time", number(m.travel_time))?;
    out.set_item("finished", m.finished)?;
    out.set_item("max_error", number(m.max_error))?;
    out.set_item("max_error_2nd_half", number(m.max_error_2nd_half))?;
    out.set_item("rms_error", number(m.rms_error))?;
    out.set_item("non_finite_errors", m.non_finite_errors)?;
    out.set_item("path_length", number(m.path_length))?;
    out.set_item("max_torque", m.max_torque.iter().map(|v| number(*v)).collect::<Vec<_>>())?;
    out.set_item("saturation_time", number(m.saturation_time))?;
    Ok(out)
}

/// The shipped robots: `name, dof, tool_frame, torque_limits, revolute` of each.
#[pyfunction]
pub fn robots<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for r in scenario::shipped_robots() {
        let d = PyDict::new(py);
        d.set_item("name", &r.name)?;
        d.set_item("dof", r.dof)?;
        d.set_item("tool_frame", &r.tool_frame)?;
        d.set_item("torque_limits", r.torque_limits.clone())?;
        d.set_item("revolute", r.revolute.clone())?;
        out.append(d)?;
    }
    Ok(out)
}

/// Registers the scenario classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(robots, m)?)?;
    let keys = PyDict::new(m.py());
    for (short, path) in scenario::scaler_keys() {
        keys.set_item(short, path)?;
    }
    m.add("SCALER_KEYS", keys)?;
    m.add("METRICS", PyTuple::new(m.py(), scenario::METRICS.map(|(name, _)| name))?)?;
    Ok(())
}
