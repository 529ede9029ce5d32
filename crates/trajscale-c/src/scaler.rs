//! The bare time scaler: clock time and a scalar tracking error in, original time `s` out.

use trajscale::{Tick, TimeScaler};

use crate::config::TsScalerConfig;
use crate::status::{act, construct, deref, deref_mut, free, get, guard, non_null, status_code, TsStatus};

/// An on-line time scaler (opaque): the map `s = a·t + b` and its periodic check. Build it with
/// `ts_time_scaler_new`, release it with `ts_time_scaler_free`. Not thread-safe: one thread at a
/// time.
pub struct TsTimeScaler {
    pub(crate) inner: TimeScaler,
}

/// The outcome of one update.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct TsTick {
    /// Original time `s` [s] for this clock time (in [0, T_orig]).
    pub s: f64,
    /// Rate `ds/dt` [1] (0 once finished).
    pub rate: f64,
    /// `d²s/dt²` [1/s]: non-zero only while a `rate_slew` ramp is active or the rate is governed.
    pub rate_dot: f64,
    /// Whether a check fired at this update.
    pub checked: bool,
    /// `TS_WORKING`, `TS_FINISHED` or `TS_CLOCK_IGNORED` (the update's return value).
    pub status: TsStatus,
}

impl From<Tick> for TsTick {
    fn from(t: Tick) -> Self {
        let Tick { s, rate, rate_dot, checked, status } = t; // exhaustive: a new core field fails here
        Self { s, rate, rate_dot, checked, status: status_code(status) }
    }
}

/// Builds a time scaler at rest at `s = 0` from `*cfg` and stores it in `*out` (NULL on failure).
/// Returns `TS_OK`, `TS_ERR_NULL`, or `TS_ERR_INVALID_CONFIG` (the message names the field).
///
/// # Safety
/// `cfg` must be NULL or point to a valid config; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_new(cfg: *const TsScalerConfig, out: *mut *mut TsTimeScaler) -> TsStatus {
    construct("ts_time_scaler_new", out, || Ok(TsTimeScaler { inner: deref(cfg, "cfg")?.time_scaler(None)? }))
}

/// Releases a time scaler; NULL is ignored.
///
/// # Safety
/// `h` must be NULL or a handle from `ts_time_scaler_new` not yet freed.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_free(h: *mut TsTimeScaler) {
    free(h)
}

/// Advances to clock time `t` [s] with tracking error `error` [%] (read only when a check fires;
/// NaN or infinite counts as a large error) and writes the outcome into `*out`. Returns
/// `TS_WORKING`, `TS_FINISHED`, `TS_CLOCK_IGNORED` (`t` earlier than the last one, or not
/// finite), or `TS_ERR_NULL`. Allocates nothing.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_update(h: *mut TsTimeScaler, t: f64, error: f64, out: *mut TsTick) -> TsStatus {
    guard("ts_time_scaler_update", || {
        let out = non_null(out, "out")?;
        let h = deref_mut(h, "h")?;
        let tick = h.inner.update(t, error);
        out.write(tick.into());
        Ok(status_code(tick.status))
    })
}

/// Back to the state right after construction (`s = 0`, rate 1, travel time `T_orig`).
/// Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_reset(h: *mut TsTimeScaler) -> TsStatus {
    act("ts_time_scaler_reset", h, |h| {
        h.inner.reset();
        Ok(())
    })
}

/// Writes the current rate `a = ds/dt` [1] (0 once finished) into `*out`.
/// Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_rate(h: *const TsTimeScaler, out: *mut f64) -> TsStatus {
    get("ts_time_scaler_rate", h, out, |h| Ok(h.inner.rate()))
}

/// Writes the offset `b` [s] of the map `s = a·t + b` into `*out`.
/// Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_offset(h: *const TsTimeScaler, out: *mut f64) -> TsStatus {
    get("ts_time_scaler_offset", h, out, |h| Ok(h.inner.offset()))
}

/// Writes the travel time `T` [s] (the clock time at which `s` reaches `T_orig` under the current
/// map) into `*out`. Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_travel_time(h: *const TsTimeScaler, out: *mut f64) -> TsStatus {
    get("ts_time_scaler_travel_time", h, out, |h| Ok(h.inner.travel_time()))
}

/// Writes whether `s` has reached `T_orig` into `*out`. Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_finished(h: *const TsTimeScaler, out: *mut bool) -> TsStatus {
    get("ts_time_scaler_finished", h, out, |h| Ok(h.inner.finished()))
}

/// Writes the original time `s` [s] of the last update into `*out`. Returns `TS_OK` or
/// `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_s(h: *const TsTimeScaler, out: *mut f64) -> TsStatus {
    get("ts_time_scaler_s", h, out, |h| Ok(h.inner.s()))
}
