//! What the scaler classes share below them: borrowing a Python object for a call, the scaler's
//! configuration from keywords (the core's serde form), and the pickled tuples of its state.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::PyClass;
use trajscale::{GovernorState, Hold, ScalerConfig, ScalerState, SpeedAwareState, SpeedCaps, Status, Tick};

use crate::convert::toml_value;
use crate::errors::{busy, config_error, config_error_at, IntoPyResult};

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

/// The scaler's configuration from keyword arguments, read by the core's serde form (its keys,
/// defaults and checks; an unknown or mistyped keyword is a `ConfigError` naming it).
pub fn config_from(keywords: Option<&Bound<'_, PyDict>>) -> PyResult<ScalerConfig> {
    let mut table = toml::Table::new();
    for (key, value) in keywords.into_iter().flat_map(|k| k.iter()) {
        let key: String = key.extract()?;
        match toml_value(&value)? {
            Ok(Some(value)) => drop(table.insert(key, value)),
            Ok(None) => {}
            Err(what) => return Err(config_error_at(&key, format!("must be {what}"))),
        }
    }
    trajscale_scenario::from_table::<ScalerConfig>(&table).map_err(|(key, message)| {
        // A rule between keys names its key in the core's message (`invalid `rate_jerk`: ...`).
        let key = match key.is_empty() {
            true => message.split('`').nth(1).unwrap_or("config").to_string(),
            false => key,
        };
        config_error_at(&key, message)
    })
}

/// The configuration's keys and values as a dict (the core's serde form).
pub fn config_dict<'py>(py: Python<'py>, cfg: &ScalerConfig) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(cfg).map_err(|e| config_error("config", e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A configuration pickled as JSON (the core's serde form) for a path of `duration` [s].
pub fn config_of_json(duration: f64, json: &str) -> PyResult<ScalerConfig> {
    let cfg: ScalerConfig = serde_json::from_str(json).map_err(|e| config_error("config", e.to_string()))?;
    Ok(ScalerConfig { duration, ..cfg })
}

/// A configuration as the JSON its pickle holds.
pub fn config_json(cfg: &ScalerConfig) -> PyResult<String> {
    serde_json::to_string(cfg).map_err(|e| config_error("config", e.to_string()))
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

/// The scaler's state as `(rate, target, offset, s, travel_time, t_last, t_next, started,
/// finished)`, the governed rate's and the speed-aware fit's `(gains, covariance, last)`, if any
/// (for pickling).
pub type StateTuple = ((f64, f64, f64, f64, f64, f64, f64, bool, bool), Option<GovernorTuple>, Option<FitTuple>);

/// The speed-aware fit's state as `(gains, covariance, last)`.
pub type FitTuple = ([f64; 2], [f64; 4], [f64; 3]);

/// A state as a [`StateTuple`].
pub fn state_tuple(st: &ScalerState) -> StateTuple {
    let plain = (st.rate, st.target, st.offset, st.s, st.travel_time, st.t_last, st.t_next, st.started, st.finished);
    let fit = st.speed_fit.as_ref().map(|f| (f.gains, f.covariance, f.last));
    (plain, st.governor.as_ref().map(governor_tuple), fit)
}

/// A [`StateTuple`] of a motion lasting `duration` [s] as a state.
pub fn state_from((plain, governor, fit): StateTuple, duration: f64) -> PyResult<ScalerState> {
    let (rate, target, offset, s, travel_time, t_last, t_next, started, finished) = plain;
    let governor = governor.map(|g| governor_from(g, duration)).transpose()?;
    let speed_fit = fit.map(|(gains, covariance, last)| SpeedAwareState { gains, covariance, last });
    Ok(ScalerState { rate, target, offset, s, travel_time, t_last, t_next, started, finished, governor, speed_fit })
}

/// The governed rate's state as `(rate_accel, rate_jerk, caps, rate, rate_dot, override, hold,
/// fallback)` with `hold` 0 running, 1 paused, 2 stopped.
pub type GovernorTuple = (f64, f64, Option<Vec<f64>>, f64, f64, f64, u8, Option<f64>);

fn governor_tuple(g: &GovernorState) -> GovernorTuple {
    let hold = match g.hold {
        Hold::Run => 0,
        Hold::Pause => 1,
        Hold::Stop => 2,
    };
    let caps = g.caps.as_ref().map(|c| c.caps().to_vec());
    (g.limits.rate_accel, g.limits.rate_jerk, caps, g.rate, g.rate_dot, g.speed_override, hold, g.fallback)
}

fn governor_from(
    (rate_accel, rate_jerk, caps, rate, rate_dot, speed_override, hold, fallback): GovernorTuple,
    duration: f64,
) -> PyResult<GovernorState> {
    let hold = match hold {
        0 => Hold::Run,
        1 => Hold::Pause,
        2 => Hold::Stop,
        _ => return Err(config_error("hold", format!("must be 0, 1 or 2, got {hold}"))),
    };
    let caps = caps.map(|c| SpeedCaps::from_cells(duration, c)).transpose().py()?;
    let limits = trajscale::RateLimits { rate_accel, rate_jerk };
    Ok(GovernorState { limits, caps, rate, rate_dot, speed_override, hold, fallback })
}
