//! The speed-aware policy (docs/speed-aware.md) in C: its parameters, its constructor, and its
//! estimate read from a time scaler or a tracking scaler.

use trajscale::{Governed, SpeedAware, SpeedEstimate};

use crate::config::{TsPolicy, TsPolicyParams, TS_POLICY_SPEED_AWARE};
use crate::scaler::TsTimeScaler;
use crate::status::{get, TsStatus};
use crate::tracking::TsTrackingScaler;

/// Parameters of the speed-aware policy: a fit of the error against the reference's speed sets
/// the largest rate whose predicted speed-dependent error is within
/// `max(target − static part, speed_error)`. The policy gives the rate itself (the mode does not
/// apply), within `[min_rate, max_rate]`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TsSpeedAware {
    /// Total error to aim at [%, or the error's unit] (finite, > 0).
    pub target: f64,
    /// Speed-dependent error always allowed [error unit] (finite, > 0).
    pub speed_error: f64,
    /// Time constant of the fit's forgetting [s] (finite, > 0; the core's default 1).
    pub memory: f64,
}

impl From<TsSpeedAware> for SpeedAware {
    fn from(p: TsSpeedAware) -> Self {
        SpeedAware { target: p.target, speed_error: p.speed_error, memory: p.memory }
    }
}

/// The speed-aware policy's estimate after the last check.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct TsSpeedEstimate {
    /// Whether there is one (false before the first check, or for another policy: then every
    /// other field is 0).
    pub valid: bool,
    /// The part of the error no rate removes [error unit].
    pub static_error: f64,
    /// Sensitivity to the reference speed `‖θ'(s)‖·ṡ` [error unit per unit/s].
    pub speed_gain: f64,
    /// Sensitivity to the reference acceleration `‖θ''(s)‖·ṡ²` [error unit per unit/s²].
    pub accel_gain: f64,
    /// Speed-dependent part predicted at the last check [error unit].
    pub speed_error: f64,
    /// What the speed-dependent part may be [error unit].
    pub budget: f64,
}

impl From<Option<SpeedEstimate>> for TsSpeedEstimate {
    fn from(e: Option<SpeedEstimate>) -> Self {
        match e {
            None => Self::default(),
            Some(e) => {
                let SpeedEstimate { static_error, speed_gain, accel_gain, speed_error, budget } = e; // exhaustive
                Self { valid: true, static_error, speed_gain, accel_gain, speed_error, budget }
            }
        }
    }
}

/// A speed-aware policy with `target > 0` and `speed_error > 0` [error unit] and `memory > 0`
/// [s] (e.g. 1). Not validated here.
#[no_mangle]
pub extern "C" fn ts_policy_speed_aware(target: f64, speed_error: f64, memory: f64) -> TsPolicy {
    TsPolicy {
        kind: TS_POLICY_SPEED_AWARE,
        params: TsPolicyParams { speed_aware: TsSpeedAware { target, speed_error, memory } },
    }
}

/// Writes the estimate of the time scaler behind `h` into `*out`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
unsafe fn estimate<H: Governed>(name: &'static str, h: *const H, out: *mut TsSpeedEstimate) -> TsStatus {
    get(name, h, out, |h| Ok(h.time_scaler().estimate().into()))
}

/// Writes the speed-aware estimate of a time scaler into `*out` (`valid` false if none).
/// Returns `TS_OK` or `TS_ERR_NULL`. Allocates nothing.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_estimate(h: *const TsTimeScaler, out: *mut TsSpeedEstimate) -> TsStatus {
    estimate("ts_time_scaler_estimate", h, out)
}

/// Writes the speed-aware estimate of a tracking scaler into `*out` (`valid` false if none).
/// Returns `TS_OK` or `TS_ERR_NULL`. Allocates nothing.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_estimate(h: *const TsTrackingScaler, out: *mut TsSpeedEstimate) -> TsStatus {
    estimate("ts_tracking_estimate", h, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ts_scaler_config_default;
    use crate::scaler::{ts_time_scaler_free, ts_time_scaler_new, ts_time_scaler_update, TsTick};
    use crate::status::{TS_ERR_INVALID_CONFIG, TS_ERR_NULL, TS_OK};

    #[test]
    fn a_speed_aware_scaler_built_from_c_reports_its_estimate() {
        let cfg = ts_scaler_config_default(10.0, 0.05, ts_policy_speed_aware(2.0, 0.5, 1.0));
        let mut h = std::ptr::null_mut();
        let mut tick = TsTick::default();
        let mut est = TsSpeedEstimate::default();
        unsafe {
            assert_eq!(ts_time_scaler_new(&cfg, &mut h), TS_OK);
            assert_eq!(ts_time_scaler_estimate(h, &mut est), TS_OK);
            assert!(!est.valid);
            // The error is 1 + 2·rate: the scalar scaler's speed is its rate.
            for i in 0..3000 {
                let e = 1.0 + 2.0 * tick.rate.max(0.0);
                ts_time_scaler_update(h, i as f64 * 1e-3, if i == 0 { 3.0 } else { e }, &mut tick);
            }
            assert_eq!(ts_time_scaler_estimate(h, &mut est), TS_OK);
            // The two parts add up to the last error, 1 + 2·rate at that check (the rate has moved
            // by less than 1 % since), and the new rate spends the budget: rate·speed_gain = budget.
            assert!(est.valid && est.speed_gain > 0.0, "{est:?}");
            assert!((est.static_error + est.speed_error - (1.0 + 2.0 * tick.rate)).abs() < 1e-2, "{est:?}");
            assert!((tick.rate * est.speed_gain - est.budget).abs() < 1e-9, "{est:?} {}", tick.rate);
            assert_eq!(ts_time_scaler_estimate(h, std::ptr::null_mut()), TS_ERR_NULL);
            ts_time_scaler_free(h);
            let bad = ts_scaler_config_default(10.0, 0.05, ts_policy_speed_aware(2.0, 0.0, 1.0));
            assert_eq!(ts_time_scaler_new(&bad, &mut h), TS_ERR_INVALID_CONFIG);
        }
    }
}
