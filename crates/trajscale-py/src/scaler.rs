//! Python `TimeScaler`, `SemiConstant` and `Hyperbolic`: the scalar-error form of the scaler.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use pyo3::PyClass;
use trajscale::{Mode, Policy, ScalerConfig, ScalerState, Status, Tick};

use crate::convert::{reserve, Vector, SIGNAL_STRIDE};
use crate::errors::{busy, config_error, shape_error, IntoPyResult};
use crate::governor::{governor_from, governor_tuple, GovernorTuple};
use crate::paths::core_function;

/// The object borrowed for a mutating call, or a clear error if another call holds it.
pub fn exclusive<'py, T: PyClass<Frozen = pyo3::pyclass::boolean_struct::False>>(
    slf: &Bound<'py, T>,
) -> PyResult<PyRefMut<'py, T>> {
    slf.try_borrow_mut().map_err(|_| busy(T::NAME))
}

/// The object borrowed for a read, or a clear error if a mutating call holds it.
pub fn shared<'py, T: PyClass>(slf: &Bound<'py, T>) -> PyResult<PyRef<'py, T>> {
    slf.try_borrow().map_err(|_| busy(T::NAME))
}

/// Semi-constant policy (eq. 19): rate factor `speedup` (≥ 1) if the error `e < e1`, 1 if
/// `e1 ≤ e < e2`, `slowdown` (in (0, 1]) if `e ≥ e2`; errors `0 ≤ e1 < e2` [%], factors [1]
/// (> 1: faster). Immutable: may be shared between threads.
#[pyclass(module = "trajscale._core", frozen)]
#[derive(Clone)]
pub struct SemiConstant {
    pub policy: Policy,
}

#[pymethods]
impl SemiConstant {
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

    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyDict>) -> Py<Self> {
        slf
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

#[pymethods]
impl Hyperbolic {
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

    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyDict>) -> Py<Self> {
        slf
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
fn policy_object(py: Python<'_>, policy: Policy) -> PyResult<Bound<'_, PyAny>> {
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
/// `mode` is how a factor changes the travel time: `"total"` (eq. 24), `"remaining"` or
/// `"absolute"`; `initial_check` checks at the first update too (the travel time may only grow
/// there); the rate `ds/dt` stays in `[min_rate, max_rate]` (`min_rate` in (0, 1],
/// `max_rate` ≥ 1); with `rate_slew` [1/s] the rate ramps to a new value instead of jumping;
/// with `rate_accel` [1/s] and `rate_jerk` [1/s²] the rate is governed (jerk-limited, from rest).
///
/// Given to a `TrackingScaler`, this object is the one it drives (its `rate`, `s`, ... are the
/// tracker's); a newer `TrackingScaler` given the same object takes it over. Mutable: use it
/// from one thread at a time (concurrent use raises `RuntimeError`); pickle and `copy` make an
/// independent scaler in the same state, which resumes exactly.
#[pyclass(module = "trajscale._core")]
pub struct TimeScaler {
    pub inner: trajscale::TimeScaler,
    pub last: Option<Tick>,
    /// Token of the `TrackingScaler` that drives this scaler (0: none).
    pub driver: u64,
}

impl TimeScaler {
    /// A scaler with `cfg` continuing from `state`.
    fn resumed(cfg: ScalerConfig, state: ScalerState, last: Option<Tick>) -> PyResult<Self> {
        Ok(Self { inner: trajscale::TimeScaler::from_state(cfg, state).py()?, last, driver: 0 })
    }

    /// A new scaler, not driven by any tracker, in this one's state.
    pub fn duplicate(&self) -> Self {
        Self { inner: self.inner.clone(), last: self.last, driver: 0 }
    }
}

/// The configuration from the constructor's arguments.
#[allow(clippy::too_many_arguments)]
fn config(
    duration: f64,
    t_check: f64,
    policy: &Bound<'_, PyAny>,
    mode: &str,
    initial_check: bool,
    min_rate: f64,
    max_rate: f64,
    rate_slew: Option<f64>,
) -> PyResult<ScalerConfig> {
    Ok(ScalerConfig {
        mode: Mode::parse(mode).py()?,
        initial_check,
        min_rate,
        max_rate,
        rate_slew,
        ..ScalerConfig::new(duration, t_check, extract_policy(policy)?)
    })
}

/// A status code as the core's [`Status`].
fn status_from(code: i32) -> PyResult<Status> {
    match code {
        0 => Ok(Status::Working),
        1 => Ok(Status::Finished),
        2 => Ok(Status::ClockIgnored),
        _ => Err(config_error("status", format!("must be 0, 1 or 2, got {code}"))),
    }
}

/// The last tick as a tuple `(s, rate, rate_dot, checked, status)` (for pickling).
pub type TickTuple = (f64, f64, f64, bool, i32);

/// A tick as a [`TickTuple`].
pub fn tick_tuple(tick: &Tick) -> TickTuple {
    (tick.s, tick.rate, tick.rate_dot, tick.checked, tick.status as i32)
}

/// A [`TickTuple`] as a tick.
pub fn tick_from((s, rate, rate_dot, checked, status): TickTuple) -> PyResult<Tick> {
    Ok(Tick { s, rate, rate_dot, checked, status: status_from(status)? })
}

/// The scaler's state as `(rate, target, offset, s, travel_time, t_last, t_next, started, finished)`.
type StateTuple = (f64, f64, f64, f64, f64, f64, f64, bool, bool);

/// Rebuilds a pickled `TimeScaler` from its settings, its state (with the governed rate's, if
/// any) and its last tick.
#[pyfunction]
#[pyo3(name = "_restore_time_scaler", signature = (duration, t_check, policy, mode, initial_check, min_rate, max_rate, rate_slew, state, last, governor = None, speed_fit = None))]
#[allow(clippy::too_many_arguments)]
pub fn restore_time_scaler(
    duration: f64,
    t_check: f64,
    policy: &Bound<'_, PyAny>,
    mode: &str,
    initial_check: bool,
    min_rate: f64,
    max_rate: f64,
    rate_slew: Option<f64>,
    state: StateTuple,
    last: Option<TickTuple>,
    governor: Option<GovernorTuple>,
    speed_fit: Option<crate::speed_aware::FitTuple>,
) -> PyResult<TimeScaler> {
    let cfg = config(duration, t_check, policy, mode, initial_check, min_rate, max_rate, rate_slew)?;
    let (rate, target, offset, s, travel_time, t_last, t_next, started, finished) = state;
    let governor = governor.map(|g| governor_from(g, duration)).transpose()?;
    let speed_fit = speed_fit.map(crate::speed_aware::fit_from);
    let state =
        ScalerState { rate, target, offset, s, travel_time, t_last, t_next, started, finished, governor, speed_fit };
    TimeScaler::resumed(cfg, state, last.map(tick_from).transpose()?)
}

#[pymethods]
impl TimeScaler {
    #[new]
    #[pyo3(signature = (duration, t_check, policy, *, mode = "total", initial_check = false, min_rate = 0.05, max_rate = 4.0, rate_slew = None, rate_accel = None, rate_jerk = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        duration: f64,
        t_check: f64,
        policy: &Bound<'_, PyAny>,
        mode: &str,
        initial_check: bool,
        min_rate: f64,
        max_rate: f64,
        rate_slew: Option<f64>,
        rate_accel: Option<f64>,
        rate_jerk: Option<f64>,
    ) -> PyResult<Self> {
        let cfg = config(duration, t_check, policy, mode, initial_check, min_rate, max_rate, rate_slew)?;
        Ok(Self { inner: crate::governor::build_scaler(cfg, rate_accel, rate_jerk)?, last: None, driver: 0 })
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

    /// Back to the start of the motion.
    fn reset(slf: &Bound<'_, Self>) -> PyResult<()> {
        let mut this = exclusive(slf)?;
        this.inner.reset();
        this.last = None;
        Ok(())
    }

    /// Current rate `ds/dt` [1] (0 once finished).
    #[getter]
    fn rate(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.rate())
    }

    /// Offset `b` [s] of the time map `s = a·t + b`.
    #[getter]
    fn offset(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.offset())
    }

    /// Clock time [s] at which the motion ends under the current map.
    #[getter]
    fn travel_time(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.travel_time())
    }

    /// Whether `s` has reached the path's end.
    #[getter]
    fn finished(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf)?.inner.finished())
    }

    /// Original time `s` [s] at the last update.
    #[getter]
    fn s(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.s())
    }

    /// Original travel time `T_orig` [s].
    #[getter]
    fn duration(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(shared(slf)?.inner.config().duration)
    }

    /// Whether the last update fired a check.
    #[getter]
    fn checked(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf)?.last.is_some_and(|t| t.checked))
    }

    /// Warning flag: the last update's clock went backwards or was not finite, so it was ignored.
    #[getter]
    fn clock_ignored(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf)?.last.is_some_and(|t| t.status == Status::ClockIgnored))
    }

    /// Status code of the last update (0 working, 1 finished, 2 clock ignored).
    #[getter]
    fn status(slf: &Bound<'_, Self>) -> PyResult<i32> {
        Ok(shared(slf)?.last.map_or(Status::Working as i32, |t| t.status as i32))
    }

    /// Pickles the settings and the exact state: the copy resumes bit for bit.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = shared(slf)?;
        let cfg = *this.inner.config();
        let st = this.inner.state();
        let state: StateTuple =
            (st.rate, st.target, st.offset, st.s, st.travel_time, st.t_last, st.t_next, st.started, st.finished);
        let args = (
            cfg.duration,
            cfg.t_check,
            policy_object(py, cfg.policy)?,
            cfg.mode.name(),
            cfg.initial_check,
            cfg.min_rate,
            cfg.max_rate,
            cfg.rate_slew,
            state,
            this.last.as_ref().map(tick_tuple),
            st.governor.as_ref().map(governor_tuple),
            st.speed_fit.as_ref().map(crate::speed_aware::fit_tuple),
        );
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
