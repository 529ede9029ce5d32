//! The governed, jerk-limited rate (docs/smooth-scaling.md): operator override, speed caps,
//! pause / resume / stop, progress with a remaining-time bound, and the speed-scaling factor, for
//! the tracking scaler and the bare time scaler. The rate is governed when the config's
//! `rate_accel` and `rate_jerk` are set; otherwise these calls fail with `TS_ERR_INVALID_CONFIG`.

use std::ffi::c_void;

use trajscale::{
    Governed, Path, Progress, SpeedCaps, SpeedFactorUnit, StopReport, TaskMap, TimeScaler, TrackingScaler,
};

use crate::scaler::TsTimeScaler;
use crate::status::{deref, deref_mut, guard, non_null, slice, Fail, TsStatus, TS_OK};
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
#[derive(Debug, Clone, Copy)]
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
        Self {
            s: p.s,
            fraction: p.fraction,
            rate: p.rate,
            remaining: p.remaining,
            remaining_bound: p.remaining_bound,
            paused: p.paused,
            stopped: p.stopped,
            finished: p.finished,
            late: p.late,
        }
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
        Self { t_rest: r.t_rest, s_rest: r.s_rest }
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

/// A C task map callback as a core `TaskMap`.
struct CallbackMap {
    map: unsafe extern "C" fn(*const f64, usize, *mut f64, usize, *mut c_void),
    user: *mut c_void,
    dof: usize,
    dim: usize,
}

impl TaskMap for CallbackMap {
    fn dof(&self) -> usize {
        self.dof
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        // SAFETY: the caller of ts_tracking_set_caps promised a valid callback; the buffers are
        // ours and have the lengths passed.
        unsafe { (self.map)(q.as_ptr(), q.len(), out.as_mut_ptr(), out.len(), self.user) }
    }
}

/// The core's caps from a C description, over `path`.
///
/// # Safety
/// `joint_velocity` must be NULL or valid for `joint_velocity_len` values; `tool_map` valid.
unsafe fn caps_of(cfg: &TsCapsConfig, path: &impl Path) -> Result<SpeedCaps, Fail> {
    let joint = if cfg.joint_velocity.is_null() {
        None
    } else {
        let v = slice(cfg.joint_velocity, cfg.joint_velocity_len, "joint_velocity")?;
        Some(SpeedCaps::joint_velocity(path, v, cfg.cells)?)
    };
    let tool = if cfg.tool_speed == 0.0 {
        None
    } else {
        let map = cfg.tool_map.ok_or(Fail::Null("tool_map"))?;
        if cfg.tool_dim == 0 {
            return Err(
                trajscale::Error::InvalidConfig { field: "tool_dim", reason: "must be at least 1".into() }.into()
            );
        }
        let map = CallbackMap { map, user: cfg.tool_map_user, dof: path.dof(), dim: cfg.tool_dim };
        Some(SpeedCaps::tool_speed(path, &map, cfg.tool_speed, cfg.cells)?)
    };
    let angular = if cfg.tool_angular_speed == 0.0 {
        None
    } else {
        let map = cfg.rotation_map.ok_or(Fail::Null("rotation_map"))?;
        let map = CallbackMap { map, user: cfg.rotation_map_user, dof: path.dof(), dim: 9 };
        Some(SpeedCaps::tool_angular_speed(path, &map, cfg.tool_angular_speed, cfg.cells)?)
    };
    let mut caps: Option<SpeedCaps> = None;
    for c in [joint, tool, angular].into_iter().flatten() {
        caps = Some(match caps {
            Some(a) => a.min(&c)?,
            None => c,
        });
    }
    caps.ok_or_else(|| {
        trajscale::Error::InvalidConfig {
            field: "caps",
            reason: "set joint_velocity, tool_speed or tool_angular_speed".into(),
        }
        .into()
    })
}

/// Runs `f` on the tracking scaler behind `h`.
unsafe fn on_tracking(
    name: &'static str,
    h: *mut TsTrackingScaler,
    f: impl FnOnce(&mut TrackingScaler<trajscale::PiecewisePath, crate::pose::ErrorMap>) -> Result<(), Fail>,
) -> TsStatus {
    guard(name, || {
        f(&mut deref_mut(h, "h")?.inner)?;
        Ok(TS_OK)
    })
}

/// Runs `f` on the time scaler behind `h`.
unsafe fn on_scaler(
    name: &'static str,
    h: *mut TsTimeScaler,
    f: impl FnOnce(&mut TimeScaler) -> Result<(), Fail>,
) -> TsStatus {
    guard(name, || {
        f(&mut deref_mut(h, "h")?.inner)?;
        Ok(TS_OK)
    })
}

fn to_unit(u: TsSpeedFactorUnit) -> Result<SpeedFactorUnit, Fail> {
    match u {
        TS_SPEED_FACTOR_FRACTION => Ok(SpeedFactorUnit::Fraction),
        TS_SPEED_FACTOR_PERCENT => Ok(SpeedFactorUnit::Percent),
        u => Err(trajscale::Error::InvalidConfig {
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
    on_tracking("ts_tracking_set_override", h, |t| Ok(t.set_override(fraction)?))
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
    guard("ts_tracking_set_caps", || {
        let h = deref_mut(h, "h")?;
        let caps = caps_of(deref(caps, "caps")?, h.inner.path())?;
        h.inner.set_caps(&caps)?;
        Ok(TS_OK)
    })
}

/// Brings the rate to 0 along the jerk-limited profile and holds the reference at rest on the
/// path (no check fires meanwhile). Returns `TS_OK`, `TS_ERR_NULL` or `TS_ERR_INVALID_CONFIG`
/// (the rate is not governed).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_pause(h: *mut TsTrackingScaler) -> TsStatus {
    on_tracking("ts_tracking_pause", h, |t| Ok(t.pause()?))
}

/// Returns from a pause to the governed rate. Returns `TS_OK`, `TS_ERR_NULL` or
/// `TS_ERR_INVALID_CONFIG` (after a stop, or the rate is not governed).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_resume(h: *mut TsTrackingScaler) -> TsStatus {
    on_tracking("ts_tracking_resume", h, |t| Ok(t.resume()?))
}

/// Brakes as fast as the rate limits allow, for good (until `ts_tracking_reset`), and writes when
/// (clock time, counted from the last update) and where (`s`) the reference comes to rest into
/// `*out`. Returns `TS_OK`, `TS_ERR_NULL` or `TS_ERR_INVALID_CONFIG` (the rate is not governed).
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_stop(h: *mut TsTrackingScaler, out: *mut TsStopReport) -> TsStatus {
    guard("ts_tracking_stop", || {
        let out = non_null(out, "out")?;
        let report = deref_mut(h, "h")?.inner.stop()?;
        out.write(report.into());
        Ok(TS_OK)
    })
}

/// Writes the progress after the last update into `*out` (works without rate limits too: the
/// bound then follows from the rate clamp). Returns `TS_OK` or `TS_ERR_NULL`. Allocates nothing.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_progress(h: *const TsTrackingScaler, out: *mut TsProgress) -> TsStatus {
    guard("ts_tracking_progress", || {
        let out = non_null(out, "out")?;
        out.write(deref(h, "h")?.inner.progress().into());
        Ok(TS_OK)
    })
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
    guard("ts_tracking_speed_factor", || {
        let out = non_null(out, "out")?;
        out.write(deref(h, "h")?.inner.speed_factor(to_unit(unit)?));
        Ok(TS_OK)
    })
}

/// `ts_tracking_set_override` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_set_override(h: *mut TsTimeScaler, fraction: f64) -> TsStatus {
    on_scaler("ts_time_scaler_set_override", h, |t| Ok(t.set_override(fraction)?))
}

/// Installs speed caps over `s` given per cell: `ṡ ≤ caps[k]` [1] for `s` in the k-th of `n`
/// equal cells of `[0, T_orig]` (each > 0 or INFINITY). Returns `TS_OK`, `TS_ERR_NULL`,
/// `TS_ERR_INVALID_CONFIG` or `TS_ERR_TOO_FEW_POINTS` (n = 0).
///
/// # Safety
/// `h` must be NULL or a live handle; `caps` NULL or valid for `n` values.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_set_caps(h: *mut TsTimeScaler, caps: *const f64, n: usize) -> TsStatus {
    guard("ts_time_scaler_set_caps", || {
        let h = deref_mut(h, "h")?;
        let cells = SpeedCaps::from_cells(h.inner.config().duration, slice(caps, n, "caps")?.to_vec())?;
        h.inner.set_caps(&cells)?;
        Ok(TS_OK)
    })
}

/// `ts_tracking_pause` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_pause(h: *mut TsTimeScaler) -> TsStatus {
    on_scaler("ts_time_scaler_pause", h, |t| Ok(t.pause()?))
}

/// `ts_tracking_resume` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_resume(h: *mut TsTimeScaler) -> TsStatus {
    on_scaler("ts_time_scaler_resume", h, |t| Ok(t.resume()?))
}

/// `ts_tracking_stop` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_stop(h: *mut TsTimeScaler, out: *mut TsStopReport) -> TsStatus {
    guard("ts_time_scaler_stop", || {
        let out = non_null(out, "out")?;
        let report = deref_mut(h, "h")?.inner.stop()?;
        out.write(report.into());
        Ok(TS_OK)
    })
}

/// `ts_tracking_progress` for a time scaler.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_time_scaler_progress(h: *const TsTimeScaler, out: *mut TsProgress) -> TsStatus {
    guard("ts_time_scaler_progress", || {
        let out = non_null(out, "out")?;
        out.write(deref(h, "h")?.inner.progress().into());
        Ok(TS_OK)
    })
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
    guard("ts_time_scaler_speed_factor", || {
        let out = non_null(out, "out")?;
        out.write(deref(h, "h")?.inner.speed_factor(to_unit(unit)?));
        Ok(TS_OK)
    })
}
