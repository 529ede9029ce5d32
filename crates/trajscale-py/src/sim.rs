//! Python adapters of the closed-loop simulation: one paper run from a flat dict of settings
//! (whole numpy columns back), and many runs in parallel (summaries back).

use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use trajscale::source::DEFAULT_GAIN;
use trajscale::{
    Faults, Mode, NearestConfig, PaperRun, PayloadChange, PiecewisePath, Policy, ScalerConfig, Summary, Timing, Trace,
};

use crate::errors::{config_error, IntoPyResult};
use crate::paths::rows;

/// Every key a run's settings may have.
pub const RUN_KEYS: &[&str] = &[
    "timing",
    "t_check",
    "policy",
    "e1",
    "e2",
    "speedup",
    "slowdown",
    "e_ok",
    "min_factor",
    "max_factor",
    "mode",
    "initial_check",
    "min_rate",
    "max_rate",
    "rate_slew",
    "nearest_back",
    "nearest_ahead",
    "nearest_samples",
    "payload",
    "friction",
    "limit_scale",
    "omega",
    "dt",
    "substeps",
    "extra_time",
    "path_samples",
    "start_on_path",
    "noise_std",
    "seed",
    "dropout",
    "payload_change_t",
    "payload_change_mass",
    "offline_path",
    "tl_margin",
    "tl_gain",
];

/// Typed reads from the settings dict, each error naming its key.
struct Settings<'a, 'py>(&'a Bound<'py, PyDict>);

impl<'py> Settings<'_, 'py> {
    fn get<T: for<'a> FromPyObject<'a, 'py>>(&self, key: &'static str, default: T) -> PyResult<T> {
        match self.0.get_item(key)? {
            None => Ok(default),
            Some(value) if value.is_none() => Ok(default),
            Some(value) => value.extract().map_err(|_| {
                config_error(
                    key,
                    format!(
                        "has the wrong type ({})",
                        value.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())
                    ),
                )
            }),
        }
    }

    fn optional<T: for<'a> FromPyObject<'a, 'py>>(&self, key: &'static str) -> PyResult<Option<T>> {
        match self.0.get_item(key)? {
            None => Ok(None),
            Some(value) if value.is_none() => Ok(None),
            Some(value) => value.extract().map(Some).map_err(|_| config_error(key, "has the wrong type")),
        }
    }
}

/// Builds a [`PaperRun`] from a flat settings dict (unknown keys are an error naming the key).
pub fn paper_run(settings: &Bound<'_, PyDict>) -> PyResult<PaperRun> {
    for key in settings.keys() {
        let key: String = key.extract()?;
        if !RUN_KEYS.contains(&key.as_str()) && key != "name" {
            return Err(config_error("key", format!("unknown setting {key:?}")));
        }
    }
    let s = Settings(settings);
    let timing_name: String = s.get("timing", "none".to_string())?;
    let timing = match timing_name.as_str() {
        "none" => Timing::Nominal,
        "offline" => Timing::Offline(offline_path(settings)?),
        "error" | "nearest" => Timing::ErrorBased {
            scaler: scaler_config(&s)?,
            nearest: (timing_name == "nearest").then(|| nearest_config(&s)).transpose()?,
        },
        // Replaced below, once the task's path settings are read.
        "hollerbach" => Timing::Nominal,
        "torque_limited" => {
            Timing::TorqueLimited { margin: s.get("tl_margin", 0.05)?, gain: s.get("tl_gain", DEFAULT_GAIN)? }
        }
        other => {
            return Err(config_error(
                "timing",
                format!("must be none, error, nearest, offline, hollerbach or torque_limited, got {other:?}"),
            ))
        }
    };
    let mut run = PaperRun::new(timing);
    run.payload = s.get("payload", run.payload)?;
    run.friction = s.get("friction", run.friction)?;
    run.limit_scale = s.get("limit_scale", run.limit_scale)?;
    run.omega = s.get("omega", run.omega)?;
    run.dt = s.get("dt", run.dt)?;
    run.substeps = s.get("substeps", run.substeps)?;
    run.extra_time = s.get("extra_time", run.extra_time)?;
    run.path_samples = s.get("path_samples", run.path_samples)?;
    run.start_on_path = s.get("start_on_path", run.start_on_path)?;
    run.faults =
        Faults { noise_std: s.get("noise_std", 0.0)?, seed: s.get("seed", 0)?, dropout: s.optional("dropout")? };
    if let Some(t) = s.optional::<f64>("payload_change_t")? {
        run.payload_change = Some(PayloadChange { t, payload: s.get("payload_change_mass", run.payload)? });
    }
    if timing_name == "hollerbach" {
        run.timing = run.hollerbach_timing().py()?;
    }
    Ok(run)
}

fn scaler_config(s: &Settings<'_, '_>) -> PyResult<ScalerConfig> {
    let policy_name: String = s.get("policy", "semi_constant".to_string())?;
    let policy = match policy_name.as_str() {
        "semi_constant" => Policy::SemiConstant {
            e1: s.get("e1", 0.5)?,
            e2: s.get("e2", 10.0)?,
            speedup: s.get("speedup", 1.05)?,
            slowdown: s.get("slowdown", 0.77)?,
        },
        "hyperbolic" => Policy::Hyperbolic {
            e_ok: s.get("e_ok", 2.0)?,
            min_factor: s.get("min_factor", 0.5)?,
            max_factor: s.get("max_factor", 1.5)?,
        },
        other => return Err(config_error("policy", format!("must be semi_constant or hyperbolic, got {other:?}"))),
    };
    let mode: String = s.get("mode", "total".to_string())?;
    let defaults = ScalerConfig::new(2.0, s.get("t_check", 0.5)?, policy);
    let cfg = ScalerConfig {
        mode: Mode::parse(&mode).py()?,
        initial_check: s.get("initial_check", false)?,
        min_rate: s.get("min_rate", defaults.min_rate)?,
        max_rate: s.get("max_rate", defaults.max_rate)?,
        rate_slew: s.optional("rate_slew")?,
        ..defaults
    };
    cfg.validate().py()?;
    Ok(cfg)
}

fn nearest_config(s: &Settings<'_, '_>) -> PyResult<NearestConfig> {
    let d = NearestConfig::default();
    let cfg = NearestConfig {
        back: s.get("nearest_back", d.back)?,
        ahead: s.get("nearest_ahead", d.ahead)?,
        samples: s.get("nearest_samples", d.samples)?,
    };
    cfg.validate().py()?;
    Ok(cfg)
}

fn offline_path(settings: &Bound<'_, PyDict>) -> PyResult<PiecewisePath> {
    let Some(path) = settings.get_item("offline_path")? else {
        return Err(config_error("offline_path", "timing \"offline\" needs an offline_path (a Sampled path)"));
    };
    match path.cast::<crate::paths::NativePath>() {
        Ok(native) => Ok(native.get().inner.clone()),
        Err(_) => {
            let get = |k: &str| path.get_item(k);
            let s: PyReadonlyArray1<'_, f64> = get("s")?.extract()?;
            let (q, dof) = rows(&get("q")?.extract::<PyReadonlyArray2<'_, f64>>()?);
            let (dq, _) = rows(&get("dq")?.extract::<PyReadonlyArray2<'_, f64>>()?);
            let (ddq, _) = rows(&get("ddq")?.extract::<PyReadonlyArray2<'_, f64>>()?);
            PiecewisePath::sampled(s.as_slice()?, &q, &dq, &ddq, dof).py()
        }
    }
}

/// Columns of a trace as numpy arrays (matrices `(ticks, dof)`).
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
    Ok(out)
}

fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("travel_time", s.travel_time)?;
    out.set_item("finished", s.finished)?;
    out.set_item("max_error", s.max_error)?;
    out.set_item("max_error_2nd_half", s.max_error_2nd_half)?;
    out.set_item("rms_error", s.rms_error)?;
    out.set_item("non_finite_errors", s.non_finite_errors)?;
    out.set_item("path_length", s.path_length)?;
    out.set_item("max_torque", &s.max_torque)?;
    out.set_item("saturation_time", s.saturation_time)?;
    Ok(out)
}

/// Checks a run's settings without simulating it (cross-field rules such as `e1 < e2` included).
#[pyfunction]
pub fn check_paper_run(settings: &Bound<'_, PyDict>) -> PyResult<()> {
    paper_run(settings).map(|_| ())
}

/// Simulates one run of the paper's task; returns `(columns, summary)`.
#[pyfunction]
pub fn simulate_paper<'py>(
    py: Python<'py>,
    settings: &Bound<'py, PyDict>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let run = paper_run(settings)?;
    let (trace, summary) = py
        .detach(|| -> trajscale::Result<(Trace, Summary)> {
            // Ctrl-C stops a long run: a pending signal interrupts it (KeyboardInterrupt). Taking
            // the GIL costs microseconds, so signals are polled at every 100th call of the hook
            // (every 10⁵ ticks, some 50 ms): a run of a few thousand ticks never pays for it.
            let calls = std::cell::Cell::new(0u32);
            let interrupt = || {
                calls.set(calls.get().wrapping_add(1));
                calls.get() % 100 == 0 && Python::attach(|py| py.check_signals().is_err())
            };
            let mut trace = Trace::default();
            run.simulate_into(&mut trace, &interrupt)?;
            let summary = trace.summary(run.dt);
            Ok((trace, summary))
        })
        .py()?;
    Ok((trace_dict(py, trace)?, summary_dict(py, &summary)?))
}

/// Simulates many runs in parallel on `threads` threads (0: all cores) and returns their
/// summaries in order (a failed run gives `None` and its message under `"error"`).
#[pyfunction]
#[pyo3(signature = (settings, threads = 0))]
pub fn simulate_paper_many<'py>(
    py: Python<'py>,
    settings: &Bound<'py, PyList>,
    threads: usize,
) -> PyResult<Bound<'py, PyList>> {
    let runs: Vec<PaperRun> = settings.iter().map(|d| paper_run(d.cast::<PyDict>()?)).collect::<PyResult<_>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| config_error("threads", e.to_string()))?;
    let results: Vec<Result<Summary, String>> = py.detach(|| {
        pool.install(|| {
            runs.par_iter()
                .map_init(Trace::default, |trace, run| {
                    run.simulate_into(trace, &|| false).map(|_| trace.summary(run.dt)).map_err(|e| e.to_string())
                })
                .collect()
        })
    });
    let out = PyList::empty(py);
    for result in results {
        match result {
            Ok(summary) => out.append(summary_dict(py, &summary)?)?,
            Err(message) => {
                let d = PyDict::new(py);
                d.set_item("error", message)?;
                out.append(d)?;
            }
        }
    }
    Ok(out)
}
