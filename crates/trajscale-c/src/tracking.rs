//! The tracking scaler: a path, the time scaler and a joint-space error in one handle; measured
//! joints in, the reference `q_ref, dq_ref, ddq_ref` (eqs. 13-15) out.

use trajscale::{ErrorMetric, Governed, JointSpace, Path, PiecewisePath, Reference, TaskMap, TrackingScaler};

use crate::config::{to_boundary, TsBoundary, TsNearestConfig, TsScalerConfig};
use crate::scaler::TsTick;
use crate::status::{
    act, check_len, construct, deref, deref_mut, free, get, guard, non_null, slice, status_code, Fail, TsStatus,
};

/// Where a C tracking scaler measures its error: the joints (`JointSpace`) or a tool pose (the
/// `FramePoseMap` of a `TsPoseMap`).
pub(crate) type ErrorMap = Box<dyn TaskMap + Send>;

/// A tracking scaler (opaque): a fixed path, its time scaler and the joint-space error
/// `e = 100·‖q − q_ref‖ / error_scale` [%], with its own reference buffer. Build it with one of
/// `ts_tracking_new_quintic`, `ts_tracking_new_spline`, `ts_tracking_new_sampled`; release it
/// with `ts_tracking_free`. Not thread-safe: one thread at a time.
pub struct TsTrackingScaler {
    pub(crate) inner: TrackingScaler<PiecewisePath, ErrorMap>,
    reference: Reference,
}

/// Runs tracking constructor `name`: the path and where its error is measured come from `parts`
/// (after `cfg` and `nearest` are checked), the config's duration is the path's, and `*out` is the
/// handle (NULL on failure).
///
/// # Safety
/// The pointers must be NULL or valid.
pub(crate) unsafe fn new_tracking(
    name: &'static str,
    cfg: *const TsScalerConfig,
    error_scale: f64,
    nearest: *const TsNearestConfig,
    out: *mut *mut TsTrackingScaler,
    parts: impl FnOnce() -> Result<(PiecewisePath, ErrorMap), Fail>,
) -> TsStatus {
    construct(name, out, || {
        let (cfg, nearest) = (deref(cfg, "cfg")?, deref(nearest, "nearest")?);
        let (path, map) = parts()?;
        let scaler = cfg.time_scaler(Some(path.duration()))?;
        let dof = path.dof();
        let metric = ErrorMetric::new(map, error_scale)?;
        let inner = TrackingScaler::new(path, scaler, metric, nearest.to_core()?)?;
        Ok(TsTrackingScaler { inner, reference: Reference::new(dof) })
    })
}

/// `path` with its error measured in joint space, `‖q − q_ref‖`.
fn in_joints(path: PiecewisePath) -> Result<(PiecewisePath, ErrorMap), Fail> {
    let map: ErrorMap = Box::new(JointSpace { dof: path.dof() });
    Ok((path, map))
}

/// The spline of `ts_tracking_new_spline` from its arguments.
///
/// # Safety
/// The pointers must be NULL or valid for the lengths given.
pub(crate) unsafe fn spline(
    times: *const f64,
    points: *const f64,
    n: usize,
    dof: usize,
    boundary: TsBoundary,
) -> Result<PiecewisePath, Fail> {
    let times = slice(times, n, "times")?;
    let points = slice(points, rows(n, dof)?, "points")?;
    Ok(PiecewisePath::spline(times, points, dof, to_boundary(boundary)?)?)
}

/// `n · dof`, or a size mismatch on `n` (against the largest `n` that fits) if that overflows.
pub(crate) fn rows(n: usize, dof: usize) -> Result<usize, Fail> {
    n.checked_mul(dof)
        .ok_or_else(|| trajscale::Error::SizeMismatch { field: "n", expected: usize::MAX / dof, got: n }.into())
}

/// Builds a tracking scaler on the rest-to-rest minimum-jerk quintic from `q0` to `q1` (`len =
/// dof` each) over `duration` [s]; see `ts_tracking_new_spline` for the other arguments.
///
/// # Safety
/// Each pointer must be NULL or valid for the lengths given.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_new_quintic(
    q0: *const f64,
    q1: *const f64,
    dof: usize,
    duration: f64,
    cfg: *const TsScalerConfig,
    error_scale: f64,
    nearest: *const TsNearestConfig,
    out: *mut *mut TsTrackingScaler,
) -> TsStatus {
    new_tracking("ts_tracking_new_quintic", cfg, error_scale, nearest, out, || {
        let (q0, q1) = (slice(q0, dof, "q0")?, slice(q1, dof, "q1")?);
        in_joints(PiecewisePath::quintic(q0, q1, duration)?)
    })
}

/// Builds a tracking scaler on the C²-continuous cubic spline through `n` waypoints: `times`
/// [s] (`len = n`, strictly increasing; the path's `s` starts at `times[0]`) and `points`
/// (row-major, `len = n·dof`), with end conditions `boundary` (`TS_BOUNDARY_CLAMPED`: rest to
/// rest, or `TS_BOUNDARY_NATURAL`). `*cfg` configures the time scaler (its `duration` is ignored:
/// the path's `times[n-1] − times[0]` is used); `error_scale` [rad or m, > 0] is the length that
/// counts as 100 % error; `*nearest` sets the nearest-point modification (`enabled = false`: off).
/// Stores the handle in `*out` (NULL on failure). Returns `TS_OK`, `TS_ERR_NULL`,
/// `TS_ERR_INVALID_CONFIG`, `TS_ERR_SIZE_MISMATCH`, `TS_ERR_NON_FINITE`, `TS_ERR_NOT_INCREASING`
/// or `TS_ERR_TOO_FEW_POINTS` (n < 2).
///
/// # Safety
/// Each pointer must be NULL or valid for the lengths given.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_new_spline(
    times: *const f64,
    points: *const f64,
    n: usize,
    dof: usize,
    boundary: TsBoundary,
    cfg: *const TsScalerConfig,
    error_scale: f64,
    nearest: *const TsNearestConfig,
    out: *mut *mut TsTrackingScaler,
) -> TsStatus {
    new_tracking("ts_tracking_new_spline", cfg, error_scale, nearest, out, || {
        in_joints(spline(times, points, n, dof, boundary)?)
    })
}

/// Builds a tracking scaler on a path sampled at `n` original times `s` [s] (`len = n`, strictly
/// increasing) with positions `q`, velocities `dq` [unit/s] and accelerations `ddq` [unit/s²]
/// (each row-major, `len = n·dof`); between samples the unique quintic matching both ends is
/// used. The other arguments and the return codes are those of `ts_tracking_new_spline`.
///
/// # Safety
/// Each pointer must be NULL or valid for the lengths given.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_new_sampled(
    s: *const f64,
    q: *const f64,
    dq: *const f64,
    ddq: *const f64,
    n: usize,
    dof: usize,
    cfg: *const TsScalerConfig,
    error_scale: f64,
    nearest: *const TsNearestConfig,
    out: *mut *mut TsTrackingScaler,
) -> TsStatus {
    new_tracking("ts_tracking_new_sampled", cfg, error_scale, nearest, out, || {
        let s = slice(s, n, "s")?;
        let len = rows(n, dof)?;
        let (q, dq, ddq) = (slice(q, len, "q")?, slice(dq, len, "dq")?, slice(ddq, len, "ddq")?);
        in_joints(PiecewisePath::sampled(s, q, dq, ddq, dof)?)
    })
}

/// Releases a tracking scaler; NULL is ignored.
///
/// # Safety
/// `h` must be NULL or a handle from a `ts_tracking_new_*` function not yet freed.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_free(h: *mut TsTrackingScaler) {
    free(h)
}

/// Advances to clock time `t` [s] with the measured joint positions `q` (`len = q_len = dof`;
/// NaN or infinite values count as a large error) and writes this tick's reference into `q_ref`,
/// `dq_ref` [unit/s] and `ddq_ref` [unit/s²] (`len = dof` each; they may alias `q` but not each
/// other) and the outcome into `*tick`. Once finished the reference holds the end point with
/// zero velocity and acceleration. Returns `TS_WORKING`, `TS_FINISHED`, `TS_CLOCK_IGNORED` (the
/// last reference again), `TS_ERR_NULL` or `TS_ERR_SIZE_MISMATCH` (`q_len` or `dof` is not the
/// path's); on an error nothing is written. Allocates nothing.
///
/// # Safety
/// `h` must be NULL or a live handle; each buffer NULL or valid for the lengths given.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_update(
    h: *mut TsTrackingScaler,
    t: f64,
    q: *const f64,
    q_len: usize,
    q_ref: *mut f64,
    dq_ref: *mut f64,
    ddq_ref: *mut f64,
    dof: usize,
    tick: *mut TsTick,
) -> TsStatus {
    guard("ts_tracking_update", || {
        let h = deref_mut(h, "h")?;
        let q = slice(q, q_len, "q")?;
        let outputs = [non_null(q_ref, "q_ref")?, non_null(dq_ref, "dq_ref")?, non_null(ddq_ref, "ddq_ref")?];
        let tick_out = non_null(tick, "tick")?;
        let path_dof = h.inner.path().dof();
        check_len("q", path_dof, q_len)?;
        check_len("dof", path_dof, dof)?;
        let result = h.inner.update(t, q, &mut h.reference)?;
        // Raw copies out of our own buffer, after the last read of `q` (which may alias an
        // output): no `&mut` to caller memory is ever formed.
        let r = &h.reference;
        for (src, dst) in [&r.q, &r.dq, &r.ddq].into_iter().zip(outputs) {
            std::ptr::copy_nonoverlapping(src.as_ptr(), dst, dof);
        }
        tick_out.write(result.into());
        Ok(status_code(result.status))
    })
}

/// Back to the start of the motion. Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_reset(h: *mut TsTrackingScaler) -> TsStatus {
    act("ts_tracking_reset", h, |h| {
        h.inner.reset();
        Ok(())
    })
}

/// Writes the number of joints into `*out`. Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_dof(h: *const TsTrackingScaler, out: *mut usize) -> TsStatus {
    get("ts_tracking_dof", h, out, |h| Ok(h.inner.path().dof()))
}

/// Writes the path's original travel time `T_orig` [s] into `*out`. Returns `TS_OK` or
/// `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_duration(h: *const TsTrackingScaler, out: *mut f64) -> TsStatus {
    get("ts_tracking_duration", h, out, |h| Ok(h.inner.path().duration()))
}

/// Writes the travel time `T` [s] under the current map into `*out`. Returns `TS_OK` or
/// `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_travel_time(h: *const TsTrackingScaler, out: *mut f64) -> TsStatus {
    get("ts_tracking_travel_time", h, out, |h| Ok(h.time_scaler().travel_time()))
}

/// Writes the current rate `ds/dt` [1] (0 once finished) into `*out`. Returns `TS_OK` or
/// `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_rate(h: *const TsTrackingScaler, out: *mut f64) -> TsStatus {
    get("ts_tracking_rate", h, out, |h| Ok(h.time_scaler().rate()))
}

/// Writes whether the motion has finished into `*out`. Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_finished(h: *const TsTrackingScaler, out: *mut bool) -> TsStatus {
    get("ts_tracking_finished", h, out, |h| Ok(h.time_scaler().finished()))
}

/// Writes the tracking error [%] measured at the last check (NaN before the first check) into
/// `*out`. Returns `TS_OK` or `TS_ERR_NULL`.
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_error(h: *const TsTrackingScaler, out: *mut f64) -> TsStatus {
    get("ts_tracking_error", h, out, |h| Ok(h.inner.last_error()))
}
