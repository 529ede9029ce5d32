//! The governed, jerk-limited rate (docs/smooth-scaling.md): operator override, speed caps,
//! pause / resume / stop, progress with a remaining-time bound, and the speed-scaling factor, for
//! the tracking scaler and the bare time scaler. The rate is governed when the config's
//! `rate_accel` and `rate_jerk` are set; otherwise these calls fail with `TS_ERR_INVALID_CONFIG`.

use std::ffi::c_void;

use trajscale::{Error, FnMap, Governed, Path, Progress, SpeedCaps, SpeedFactorUnit, StopReport, TimeScaler};

use crate::scaler::TsTimeScaler;
use crate::status::{act, deref, deref_mut, get, guard, non_null, slice, Fail, TsStatus, TS_OK};
use crate::tracking::TsTrackingScaler;

/// The unit of a speed-scaling factor: `TS_SPEED_FACTOR_FRACTION` or `TS_SPEED_FACTOR_PERCENT`.
pub type TsSpeedFactorUnit = i32;
/// `ṡ` itself: 1 is nominal speed, 0 a full pause (joint_trajectory_controller's
/// `~/speed_scaling_input`, `control_msgs/msg/SpeedScalingFactor`).
pub const TS_SPEED_FACTOR_FRACTION: TsSpeedFactorUnit = 0;
/// `100·ṡ` (Universal Robots' speed-scaling broadcaster).
pub const TS_SPEED_FACTOR_PERCENT: TsSpeedFactorUnit = 1;

/// Progress of the motion for an execution monitor (mirrors `trajscale::Progress`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct TsProgress {
    /// Original time `s` [s].
    pub s: f64,
    /// Fraction of the path done, `s / T_orig` [1].
    pub fraction: f64,
    /// Rate `ṡ` [1].
    pub rate: f64,
    /// Remaining time at the current rate, `(T_orig − s) / ṡ` [s] (INFINITY at rest, 0 once
    /// finished).
    pub remaining: f64,
    /// A bound on the remaining time [s] that holds whatever the error does, as long as the
    /// override is not lowered and no pause or stop comes (INFINITY while paused, stopped or at
    /// override 0).
    pub remaining_bound: f64,
    /// Paused (at rest or on the way there).
    pub paused: bool,
    /// Stopped (at rest or on the way there).
    pub stopped: bool,
    /// `s` has reached `T_orig`.
    pub finished: bool,
    /// The deadline (`max_duration`) cannot be met any more, even at the fastest the rate
    /// limits, the override and the caps allow (false without a deadline).
    pub late: bool,
}

impl From<Progress> for TsProgress {
    fn from(p: Progress) -> Self {
        // Exhaustive: a field added to the core's `Progress` fails to compile here until the
        // mirror has it too.
        let Progress { s, fraction, rate, remaining, remaining_bound, paused, stopped, finished, late } = p;
        Self { s, fraction, rate, remaining, remaining_bound, paused, stopped, finished, late }
    }
}

/// Where a stop brings the motion to rest.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TsStopReport {
    /// Clock time [s] at which the rate reaches 0.
    pub t_rest: f64,
    /// Original time `s` [s] where the reference comes to rest.
    pub s_rest: f64,
}

impl From<StopReport> for TsStopReport {
    fn from(r: StopReport) -> Self {
        let StopReport { t_rest, s_rest } = r; // exhaustive, as for `TsProgress`
        Self { t_rest, s_rest }
    }
}

/// A task map for the tool speed cap: writes the tool point `p` (`len = dim`) for joint positions
/// `q` (`len = dof`); `user` is passed through. Called only while caps are computed.
pub type TsTaskMapFn =
    Option<unsafe extern "C" fn(q: *const f64, dof: usize, p: *mut f64, dim: usize, user: *mut c_void)>;

/// Speed caps of a tracking scaler, known in advance along its path: joint velocity limits
/// (`ṡ ≤ min_i v_i / |θ_i'(s)|`) and a tool speed limit through a task map
/// (`ṡ ≤ v_max / ‖dp/ds‖`), each over `cells` equal cells of the path. Start from
/// `ts_caps_config_default` and set at least one of them.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TsCapsConfig {
    /// Cells over `[0, T_orig]` the caps are computed on (≥ 1; default 1000).
    pub cells: usize,
    /// Joint velocity limits [joint unit/s] (`len = joint_velocity_len = dof`, each finite and
    /// > 0), or NULL: none (the default).
    pub joint_velocity: *const f64,
    /// Length of `joint_velocity`.
    pub joint_velocity_len: usize,
    /// Tool speed limit [task unit/s] (finite, > 0) through `tool_map`; 0: none (the default).
    pub tool_speed: f64,
    /// The tool's task map; needed when `tool_speed` is set.
    pub tool_map: TsTaskMapFn,
    /// Passed to `tool_map` as `user`.
    pub tool_map_user: *mut c_void,
    /// Dimension of the tool point (≥ 1 when `tool_speed` is set).
    pub tool_dim: usize,
    /// Tool angular speed limit [rad/s] (finite, > 0) through `rotation_map`; 0: none (the
    /// default).
    pub tool_angular_speed: f64,
    /// The tool frame's rotation map (9 values: the rotation matrix / √2), e.g.
    /// `ts_frame_rotation_point` with a `TsFrameRotation` as `rotation_map_user`; needed when
    /// `tool_angular_speed` is set.
    pub rotation_map: TsTaskMapFn,
    /// Passed to `rotation_map` as `user`.
    pub rotation_map_user: *mut c_void,
}

/// No caps yet, 1000 cells: set `joint_velocity` and/or `tool_speed` (with its map).
#[no_mangle]
pub extern "C" fn ts_caps_config_default() -> TsCapsConfig {
    TsCapsConfig {
        cells: 1000,
        joint_velocity: std::ptr::null(),
        joint_velocity_len: 0,
        tool_speed: 0.0,
        tool_map: None,
        tool_map_user: std::ptr::null_mut(),
        tool_dim: 0,
        tool_angular_speed: 0.0,
        rotation_map: None,
        rotation_map_user: std::ptr::null_mut(),
    }
}

/// The C callback `map` (the argument `field`, not NULL) with its `user` pointer as a task map of
/// `dof` joints and `dim` coordinates.
fn callback(
    map: TsTaskMapFn,
    field: &'static str,
    user: *mut c_void,
    (dof, dim): (usize, usize),
) -> Result<FnMap<impl Fn(&[f64], &mut [f64])>, Fail> {
    let map = map.ok_or(Fail::Null(field))?;
    // SAFETY: the caller of ts_tracking_set_caps promised a valid callback; the buffers are ours
    // and have the lengths passed.
    let point =
        move |q: &[f64], out: &mut [f64]| unsafe { map(q.as_ptr(), q.len(), out.as_mut_ptr(), out.len(), user) };
    Ok(FnMap { dof, dim, point })
}

/// The core's caps from a C description, over `path` (`SpeedCaps::for_path`).
///
/// # Safety
/// `joint_velocity` must be NULL or valid for `joint_velocity_len` values; the maps valid.
unsafe fn caps_of(cfg: &TsCapsConfig, path: &impl Path) -> Result<SpeedCaps, Fail> {
    let given = |v: f64| v != 0.0; // 0: no such cap
    let joint = if cfg.joint_velocity.is_null() {
        None
    } else {
        Some(slice(cfg.joint_velocity, cfg.joint_velocity_len, "joint_velocity")?)
    };
    let tool = if given(cfg.tool_speed) {
        let map = callback(cfg.tool_map, "tool_map", cfg.tool_map_user, (path.dof(), cfg.tool_dim))?;
        if cfg.tool_dim == 0 {
            return Err(Error::InvalidConfig { field: "tool_dim", reason: "must be at least 1".into() }.into());
        }
        Some((map, cfg.tool_speed))
    } else {
        None
    };
    let angular = if given(cfg.tool_angular_speed) {
        let map = callback(cfg.rotation_map, "rotation_map", cfg.rotation_map_user, (path.dof(), 9))?;
        Some((map, cfg.tool_angular_speed))
    } else {
        None
    };
    let (tool, angular) = (tool.as_ref().map(|(m, v)| (m, *v)), angular.as_ref().map(|(m, w)| (m, *w)));
    Ok(SpeedCaps::for_path(path, joint, tool, angular, cfg.cells)?)
}

impl Governed for TsTimeScaler {
    fn time_scaler(&self) -> &TimeScaler {
        &self.inner
    }
    fn time_scaler_mut(&mut self) -> &mut TimeScaler {
        &mut self.inner
    }
}

impl Governed for TsTrackingScaler {
    fn time_scaler(&self) -> &TimeScaler {
        self.inner.time_scaler()
    }
    fn time_scaler_mut(&mut self) -> &mut TimeScaler {
        self.inner.time_scaler_mut()
    }
}

/// The governor's operations, each written once for every handle that owns a governed time
/// scaler (`TsTimeScaler`, `TsTrackingScaler`); the `extern "C"` entry points below only name
/// the handle type (C has no generics, and cbindgen reads no macro output).
mod op {
    use super::*;

    /// See `ts_tracking_set_override`.
    pub(super) unsafe fn set_override<H: Governed>(name: &'static str, h: *mut H, fraction: f64) -> TsStatus {
        act(name, h, |g| Ok(g.set_override(fraction)?))
    }

    /// Installs the caps `caps` computes for the handle (see `ts_tracking_set_caps`).
    pub(super) unsafe fn set_caps<H: Governed>(
        name: &'static str,
        h: *mut H,
        caps: impl FnOnce(&H) -> Result<SpeedCaps, Fail>,
    ) -> TsStatus {
        act(name, h, |g| {
            let caps = caps(g)?;
            Ok(g.set_caps(&caps)?)
        })
    }

    /// See `ts_tracking_pause`.
    pub(super) unsafe fn pause<H: Governed>(name: &'static str, h: *mut H) -> TsStatus {
        act(name, h, |g| Ok(g.pause()?))
    }

    /// See `ts_tracking_resume`.
    pub(super) unsafe fn resume<H: Governed>(name: &'static str, h: *mut H) -> TsStatus {
        act(name, h, |g| Ok(g.resume()?))
    }

    /// See `ts_tracking_stop`.
    pub(super) unsafe fn stop<H: Governed>(name: &'static str, h: *mut H, out: *mut TsStopReport) -> TsStatus {
        guard(name, || {
            let out = non_null(out, "out")?;
            out.write(deref_mut(h, "h")?.stop()?.into());
            Ok(TS_OK)
        })
    }

    /// See `ts_tracking_progress`.
    pub(super) unsafe fn progress<H: Governed>(name: &'static str, h: *const H, out: *mut TsProgress) -> TsStatus {
        get(name, h, out, |g| Ok(g.progress().into()))
    }

    /// See `ts_tracking_speed_factor`.
    pub(super) unsafe fn speed_factor<H: Governed>(
        name: &'static str,
        h: *const H,
        unit: TsSpeedFactorUnit,
        out: *mut f64,
    ) -> TsStatus {
        get(name, h, out, |g| Ok(g.speed_factor(to_unit(unit)?)))
    }
}

fn to_unit(u: TsSpeedFactorUnit) -> Result<SpeedFactorUnit, Fail> {
    match u {
        TS_SPEED_FACTOR_FRACTION => Ok(SpeedFactorUnit::Fraction),
        TS_SPEED_FACTOR_PERCENT => Ok(SpeedFactorUnit::Percent),
        u => Err(Error::InvalidConfig {
            field: "unit",
            reason: format!("must be TS_SPEED_FACTOR_FRACTION (0) or TS_SPEED_FACTOR_PERCENT (1), got {u}"),
        }
        .into()),
    }
}

/// Sets the operator override `factor` [1] in [0, 1], at any time: the commanded rate is the
/// check's decision times the override, reached along the jerk-limited profile. Returns `TS_OK`,
/// `TS_ERR_NULL` or `TS_ERR_INVALID_CONFIG` (out of range, or the rate is not governed).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_set_override(h: *mut TsTrackingScaler, fraction: f64) -> TsStatus {
    op::set_override("ts_tracking_set_override", h, fraction)
}

/// Computes the speed caps of `*caps` over the handle's path and installs them (replacing earlier
/// ones; allocates: call it before the motion). No cap is ever exceeded, also when the override or
/// a check raises the target. Returns `TS_OK`, `TS_ERR_NULL`, `TS_ERR_INVALID_CONFIG` (a bad limit,
/// no cap set, or the rate is not governed) or `TS_ERR_SIZE_MISMATCH` (`joint_velocity_len` is
/// not the path's dof).
///
/// # Safety
/// `h` must be NULL or a live handle; `caps` NULL or valid, with its pointers valid as described.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_set_caps(h: *mut TsTrackingScaler, caps: *const TsCapsConfig) -> TsStatus {
    op::set_caps("ts_tracking_set_caps", h, |t| caps_of(deref(caps, "caps")?, t.inner.path()))
}

/// Brings the rate to 0 along the jerk-limited profile and holds the reference at rest on the
/// path (no check fires meanwhile). Returns `TS_OK`, `TS_ERR_NULL` or `TS_ERR_INVALID_CONFIG`
/// (the rate is not governed).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_pause(h: *mut TsTrackingScaler) -> TsStatus {
    op::pause("ts_tracking_pause", h)
}

/// Returns from a pause to the governed rate. Returns `TS_OK`, `TS_ERR_NULL` or
/// `TS_ERR_INVALID_CONFIG` (after a stop, or the rate is not governed).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_resume(h: *mut TsTrackingScaler) -> TsStatus {
    op::resume("ts_tracking_resume", h)
}

/// Brakes as fast as the rate limits allow, for good (until `ts_tracking_reset`), and writes when
/// (clock time, counted from the last update) and where (`s`) the reference comes to rest into
/// `*out`. Returns `TS_OK`, `TS_ERR_NULL` or `TS_ERR_INVALID_CONFIG` (the rate is not governed).
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_stop(h: *mut TsTrackingScaler, out: *mut TsStopReport) -> TsStatus {
    op::stop("ts_tracking_stop", h, out)
}

/// Writes the progress after the last update into `*out` (works without rate limits too: the
/// bound then follows from the rate clamp). Returns `TS_OK` or `TS_ERR_NULL`. Allocates nothing.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_progress(h: *const TsTrackingScaler, out: *mut TsProgress) -> TsStatus {
    op::progress("ts_tracking_progress", h, out)
}

/// Writes the rate as the speed-scaling factor of `control_msgs/msg/SpeedScalingFactor` into
/// `*out`, in `unit` (`TS_SPEED_FACTOR_FRACTION`: `ṡ`; `TS_SPEED_FACTOR_PERCENT`: `100·ṡ`). With rate limits
/// its change is bounded (`|df/dt| ≤ rate_accel`, `|d²f/dt²| ≤ rate_jerk`). Returns `TS_OK`,
/// `TS_ERR_NULL` or `TS_ERR_INVALID_CONFIG` (unknown unit).
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_speed_factor(
    h: *const TsTrackingScaler,
    unit: TsSpeedFactorUnit,
    out: *mut f64,
) -> TsStatus {
    op::speed_factor("ts_tracking_speed_factor", h, unit, out)
}

/// `ts_tracking_set_override` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_set_override(h: *mut TsTimeScaler, fraction: f64) -> TsStatus {
    op::set_override("ts_time_scaler_set_override", h, fraction)
}

/// Installs speed caps over `s` given per cell: `ṡ ≤ caps[k]` [1] for `s` in the k-th of `n`
/// equal cells of `[0, T_orig]` (each > 0 or INFINITY). Returns `TS_OK`, `TS_ERR_NULL`,
/// `TS_ERR_INVALID_CONFIG` or `TS_ERR_TOO_FEW_POINTS` (n = 0).
///
/// # Safety
/// `h` must be NULL or a live handle; `caps` NULL or valid for `n` values.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_set_caps(h: *mut TsTimeScaler, caps: *const f64, n: usize) -> TsStatus {
    op::set_caps("ts_time_scaler_set_caps", h, |s| {
        Ok(SpeedCaps::from_cells(s.inner.config().duration, slice(caps, n, "caps")?.to_vec())?)
    })
}

/// `ts_tracking_pause` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_pause(h: *mut TsTimeScaler) -> TsStatus {
    op::pause("ts_time_scaler_pause", h)
}

/// `ts_tracking_resume` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_resume(h: *mut TsTimeScaler) -> TsStatus {
    op::resume("ts_time_scaler_resume", h)
}

/// `ts_tracking_stop` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_stop(h: *mut TsTimeScaler, out: *mut TsStopReport) -> TsStatus {
    op::stop("ts_time_scaler_stop", h, out)
}

/// `ts_tracking_progress` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_progress(h: *const TsTimeScaler, out: *mut TsProgress) -> TsStatus {
    op::progress("ts_time_scaler_progress", h, out)
}

/// `ts_tracking_speed_factor` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_speed_factor(
    h: *const TsTimeScaler,
    unit: TsSpeedFactorUnit,
    out: *mut f64,
) -> TsStatus {
    op::speed_factor("ts_time_scaler_speed_factor", h, unit, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use trajscale::{Policy, ScalerConfig};

    /// The field names of `Name { a: 1, b: 2 }` (a derived `Debug` of plain values).
    fn debug_fields(debug: &str) -> Vec<String> {
        let body = debug.split_once('{').expect("a struct").1.trim_end_matches(['}', ' ']);
        body.split(", ").map(|f| f.split_once(':').expect("name: value").0.trim().to_owned()).collect()
    }

    /// The field names of `typedef struct name { ... } name;` in the committed header.
    fn header_fields(name: &str) -> Vec<String> {
        let header = include_str!("../include/trajscale.h");
        let start = header.find(&format!("typedef struct {name} {{")).expect("the struct is in the header");
        let body = &header[start..start + header[start..].find(&format!("}} {name};")).unwrap()];
        let code = body.lines().map(str::trim).filter(|l| l.ends_with(';'));
        code.map(|l| l.trim_end_matches(';').rsplit(' ').next().unwrap().to_owned()).collect()
    }

    /// The C structs of the header have the core's fields, by name and in order (the conversions
    /// are exhaustive, so a field the core adds fails to compile; this checks the header too).
    #[test]
    fn the_header_mirrors_the_cores_progress_and_stop_report() {
        let cfg = ScalerConfig {
            rate: trajscale::RateMode::from_keys(None, Some(2.0), Some(20.0)).unwrap(),
            ..ScalerConfig::new(2.0, 0.1, Policy::default())
        };
        let mut scaler = TimeScaler::new(cfg).unwrap();
        assert_eq!(debug_fields(&format!("{:?}", scaler.progress())), header_fields("TsProgress"));
        assert_eq!(debug_fields(&format!("{:?}", scaler.stop().unwrap())), header_fields("TsStopReport"));
    }
}
