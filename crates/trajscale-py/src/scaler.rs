//! Python `TimeScaler`, `SemiConstant` and `Hyperbolic`: the scalar-error form of the scaler.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use trajscale::{Policy, ScalerConfig, SpeedCaps, Status, Tick};

use crate::convert::{reserve, vector, Vector, SIGNAL_STRIDE};
use crate::errors::{config_error, shape_error, IntoPyResult};
use crate::frozen::frozen_methods;
use crate::governor::governor_methods;
use crate::paths::core_function;
use crate::state::{
    config_dict, config_from, config_json, config_of_json, exclusive, shared, state_from, state_tuple, tick_from,
    tick_tuple, StateTuple, TickTuple,
};

/// Semi-constant policy (eq. 19): rate factor `speedup` (≥ 1) if the error `e < e1`, 1 if
/// `e1 ≤ e < e2`, `slowdown` (in (0, 1]) if `e ≥ e2`; errors `0 ≤ e1 < e2` [%], factors [1]
/// (> 1: faster). Immutable: may be shared between threads.
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct SemiConstant {
    pub policy: Policy,
}

frozen_methods! {
    SemiConstant,

    #[new]
    fn new(e1: f64, e2: f64, speedup: f64, slowdown: f64) -> PyResult<Self> {
        let policy = Policy::SemiConstant { e1, e2, speedup, slowdown };
        policy.validate().py()?;
        Ok(Self { policy })
    }

    /// The rate factor for error `e` [%].
    fn factor(&self, e: f64) -> f64 {
        self.policy.factor(e)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let Policy::SemiConstant { e1, e2, speedup, slowdown } = slf.get().policy else { unreachable!() };
        Ok((slf.get_type().into_any(), (e1, e2, speedup, slowdown).into_pyobject(slf.py())?))
    }

    fn __repr__(&self) -> String {
        policy_repr(&self.policy)
    }
}

/// Hyperbolic policy (eq. 21): rate factor `clamp(e_ok / e, min_factor, max_factor)` for the
/// error `e` [%], `e_ok` > 0 [%], `min_factor` in (0, 1], `max_factor` ≥ 1. Immutable: may be
/// shared between threads.
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct Hyperbolic {
    pub policy: Policy,
}

frozen_methods! {
    Hyperbolic,

    #[new]
    fn new(e_ok: f64, min_factor: f64, max_factor: f64) -> PyResult<Self> {
        let policy = Policy::Hyperbolic { e_ok, min_factor, max_factor };
        policy.validate().py()?;
        Ok(Self { policy })
    }

    /// The rate factor for error `e` [%].
    fn factor(&self, e: f64) -> f64 {
        self.policy.factor(e)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let Policy::Hyperbolic { e_ok, min_factor, max_factor } = slf.get().policy else { unreachable!() };
        Ok((slf.get_type().into_any(), (e_ok, min_factor, max_factor).into_pyobject(slf.py())?))
    }

    fn __repr__(&self) -> String {
        policy_repr(&self.policy)
    }
}

/// The Python constructor call that builds `policy`.
fn policy_repr(policy: &Policy) -> String {
    match *policy {
        Policy::SemiConstant { e1, e2, speedup, slowdown } => {
            format!("SemiConstant(e1={e1}, e2={e2}, speedup={speedup}, slowdown={slowdown})")
        }
        Policy::Hyperbolic { e_ok, min_factor, max_factor } => {
            format!("Hyperbolic(e_ok={e_ok}, min_factor={min_factor}, max_factor={max_factor})")
        }
        Policy::SpeedAware(p) => crate::speed_aware::repr(&p),
    }
}

/// The Python object of `policy`.
pub fn policy_object(py: Python<'_>, policy: Policy) -> PyResult<Bound<'_, PyAny>> {
    match policy {
        Policy::SemiConstant { .. } => Ok(Bound::new(py, SemiConstant { policy })?.into_any()),
        Policy::Hyperbolic { .. } => Ok(Bound::new(py, Hyperbolic { policy })?.into_any()),
        Policy::SpeedAware(_) => Ok(Bound::new(py, crate::speed_aware::SpeedAware { policy })?.into_any()),
    }
}

/// Reads a policy object (`SemiConstant` or `Hyperbolic`).
pub fn extract_policy(policy: &Bound<'_, PyAny>) -> PyResult<Policy> {
    if let Ok(p) = policy.cast::<SemiConstant>() {
        return Ok(p.get().policy);
    }
    if let Ok(p) = policy.cast::<Hyperbolic>() {
        return Ok(p.get().policy);
    }
    if let Ok(p) = policy.cast::<crate::speed_aware::SpeedAware>() {
        return Ok(p.get().policy);
    }
    Err(config_error("policy", "must be a SemiConstant, a Hyperbolic or a SpeedAware"))
}

/// The on-line time scaler driven by a scalar tracking error [%]: `s = a·t + b` maps clock
/// time `t` [s] to original time `s` [s] of a path lasting `duration` [s]; every `t_check` [s]
/// the error sets a new rate factor through `policy` (`SemiConstant` or `Hyperbolic`).
///
/// The other settings are keywords, the core's configuration keys with its defaults
/// (`trajscale.scaler_defaults()`): `mode` is how a factor changes the travel time (`"total"`,
/// eq. 24, `"remaining"` or `"absolute"`); `initial_check` checks at the first update too (the
/// travel time may only grow there); the rate `ds/dt` stays in `[min_rate, max_rate]`
/// (`min_rate` in (0, 1], `max_rate` ≥ 1); with `rate_slew` [1/s] the rate ramps to a new value
/// instead of jumping; with `rate_accel` [1/s] and `rate_jerk` [1/s²] it is governed
/// (jerk-limited, from rest); `max_duration` [s] is a deadline of clock time for the motion.
///
/// Mutable: use it from one thread at a time (concurrent use raises `RuntimeError`); pickle and
/// `copy` make an independent scaler in the same state, which resumes exactly. A
/// `TrackingScaler` given one starts from a copy of it and owns that copy.
#[pyclass(module = "trajscale._core")]
pub struct TimeScaler {
    pub inner: trajscale::TimeScaler,
    pub last: Option<Tick>,
}

/// Rebuilds a pickled `TimeScaler` from its duration [s], its configuration (JSON, the core's
/// serde form), its state and its last tick.
#[pyfunction]
#[pyo3(name = "_restore_time_scaler")]
pub fn restore_time_scaler(
    duration: f64,
    config: &str,
    state: StateTuple,
    last: Option<TickTuple>,
) -> PyResult<TimeScaler> {
    let cfg = config_of_json(duration, config)?;
    let inner = trajscale::TimeScaler::from_state(cfg, state_from(state, duration)?).py()?;
    Ok(TimeScaler { inner, last: last.map(tick_from).transpose()? })
}

governor_methods! {
    TimeScaler,

    #[new]
    #[pyo3(signature = (duration, t_check, policy, **config))]
    fn new(duration: f64, t_check: f64, policy: &Bound<'_, PyAny>, config: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let cfg = ScalerConfig { duration, t_check, policy: extract_policy(policy)?, ..config_from(config)? };
        Ok(Self { inner: trajscale::TimeScaler::new(cfg).py()?, last: None })
    }

    /// Original time `s` [s] for clock time `t` [s]; `error` [%] is used if a check fires.
    fn update(slf: &Bound<'_, Self>, t: f64, error: f64) -> PyResult<f64> {
        let mut this = exclusive(slf)?;
        let tick = this.inner.update(t, error);
        this.last = Some(tick);
        Ok(tick.s)
    }

    /// Runs a whole horizon in Rust: clock times `t` [s] and errors `error` [%] (1-D
    /// array-likes of one length) → dict of arrays `s`, `rate`, `travel_time`, `checked`
    /// (bool), `status` (int). Ctrl-C stops it with `KeyboardInterrupt`, the scaler then where
    /// the loop stopped.
    fn run<'py>(
        slf: &Bound<'py, Self>,
        t: &Bound<'py, PyAny>,
        error: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let py = slf.py();
        let (t, error) = (Vector::new(t, "t")?, Vector::new(error, "error")?);
        if t.len() != error.len() {
            return Err(shape_error("error", format!("`error` has length {}, expected {}", error.len(), t.len())));
        }
        let n = t.len();
        let (mut s, mut rate, mut travel) = (reserve(n, "t")?, reserve(n, "t")?, reserve(n, "t")?);
        let (mut checked, mut status) = (reserve(n, "t")?, reserve(n, "t")?);
        let mut this = exclusive(slf)?;
        for i in 0..n {
            if i % SIGNAL_STRIDE == 0 {
                py.check_signals()?;
            }
            let tick = this.inner.update(t.get(i), error.get(i));
            s.push(tick.s);
            rate.push(tick.rate);
            travel.push(this.inner.travel_time());
            checked.push(tick.checked);
            status.push(tick.status as i32);
            this.last = Some(tick);
        }
        let out = PyDict::new(py);
        out.set_item("s", s.into_pyarray(py))?;
        out.set_item("rate", rate.into_pyarray(py))?;
        out.set_item("travel_time", travel.into_pyarray(py))?;
        out.set_item("checked", checked.into_pyarray(py))?;
        out.set_item("status", status.into_pyarray(py))?;
        Ok(out)
    }

    /// Installs speed caps given per cell: `ṡ ≤ caps[k]` for `s` in the k-th of `len(caps)` equal
    /// cells of `[0, T_orig]` (array-like, each > 0 or inf; needs rate limits).
    fn set_caps(slf: &Bound<'_, Self>, caps: &Bound<'_, PyAny>) -> PyResult<()> {
        let caps = vector(caps, "caps")?;
        let mut this = exclusive(slf)?;
        let caps = SpeedCaps::from_cells(this.inner.config().duration, caps).py()?;
        this.inner.set_caps(&caps).py()
    }

    /// Original travel time `T_orig` [s].
    #[getter]
    fn duration(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.config().duration)
    }

    /// The policy (`SemiConstant` or `Hyperbolic`).
    #[getter]
    fn policy<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        policy_object(slf.py(), shared(slf)?.inner.config().policy)
    }

    /// The settings as a dict of the constructor's keywords (with `t_check` and the policy's
    /// parameters under `policy`).
    #[getter]
    fn config<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        config_dict(slf.py(), shared(slf)?.inner.config())
    }

    /// Status code of the last update (0 working, 1 finished, 2 clock ignored).
    #[getter]
    fn status(slf: &Bound<'_, Self>) -> PyResult<i32> {
        Ok(shared(slf)?.last.map_or(Status::Working as i32, |t| t.status as i32))
    }

    /// The speed-aware policy's estimate after the last check, a dict: `static_error` (the
    /// part no rate removes), `speed_error` (the part the fit puts on speed at that check),
    /// `budget` (what the speed-dependent part may be) [error unit]; `speed_gain` [error unit
    /// per unit/s] and `accel_gain` [error unit per unit/s²]. `None` before the first check or
    /// for another policy.
    fn estimate<'py>(slf: &Bound<'py, Self>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let estimate = shared(slf)?.inner.estimate();
        estimate.map(|e| crate::speed_aware::estimate_dict(slf.py(), &e)).transpose()
    }

    /// Pickles the settings and the exact state: the copy resumes bit for bit.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = shared(slf)?;
        let cfg = this.inner.config();
        let args = (cfg.duration, config_json(cfg)?, state_tuple(&this.inner.state()), this.last.as_ref().map(tick_tuple));
        Ok((core_function(py, "_restore_time_scaler")?, args.into_pyobject(py)?))
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let this = shared(slf)?;
        let inner = &this.inner;
        Ok(format!(
            "<TimeScaler s={:.6} rate={:.6} travel_time={:.6} finished={}>",
            inner.s(),
            inner.rate(),
            inner.travel_time(),
            inner.finished()
        ))
    }
}

/// The core's default scaler settings as a dict (the keywords of `TimeScaler` and their
/// defaults, `t_check` and the default policy's parameters under `policy`).
#[pyfunction]
pub fn scaler_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    config_dict(py, &ScalerConfig::default())
}

/// Every policy kind with its default parameters: `{kind: {parameter: default}}`.
#[pyfunction]
pub fn policy_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for policy in Policy::every_kind() {
        let cfg = ScalerConfig { policy, ..ScalerConfig::default() };
        let params = config_dict(py, &cfg)?.get_item("policy")?;
        params.del_item("kind")?;
        out.set_item(policy.kind(), params)?;
    }
    Ok(out)
}
