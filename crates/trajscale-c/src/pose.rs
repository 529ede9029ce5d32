//! Poses from C: a URDF robot's model (`TsMultibody`), a frame's pose and its 6 × dof
//! world-aligned Jacobian, and the task maps of a pose error (`TsPoseMap`) and of an angular speed
//! cap (`TsFrameRotation`), each callable as a `TsTaskMapFn`.

use std::ffi::{c_char, c_void, CStr};
use std::sync::Arc;

use trajscale::robot::multibody::{length_per_radian, FramePoseMap, FrameRotation, PoseCombine};
use trajscale::{Dynamics, Error, Multibody, TaskMap};

use crate::config::{TsBoundary, TsNearestConfig, TsScalerConfig};
use crate::status::{check_len, construct, deref, deref_mut, free, get, guard, non_null, slice, Fail, TsStatus, TS_OK};
use crate::tracking::{new_tracking, spline, TsTrackingScaler};

/// A URDF robot's rigid-body model (opaque, immutable: may be shared between threads). Build it
/// with `ts_multibody_from_urdf`, release it with `ts_multibody_free`.
pub struct TsMultibody {
    inner: Arc<Multibody>,
}

/// The pose of a tool frame as the task map of a pose error (opaque, immutable): points of
/// dimension 12, the tool point [m] then the frame's rotation (row-major) times `L/√2`, with
/// `L` [m/rad] the length an angle counts as.
pub struct TsPoseMap {
    inner: FramePoseMap,
}

/// The rotation of a frame as the task map of an angular speed cap (opaque, immutable): points
/// of dimension 9, the rotation matrix (row-major) divided by √2.
pub struct TsFrameRotation {
    inner: FrameRotation,
}

/// How a pose error combines its position part `Δp` [m] and its angle `θ` [rad]:
/// `TS_POSE_COMBINE_NORM` or `TS_POSE_COMBINE_LARGER`.
pub type TsPoseCombine = i32;
/// `√(Δp² + (L·θ)²)`: one distance.
pub const TS_POSE_COMBINE_NORM: TsPoseCombine = 0;
/// `max(Δp, L·θ)`: two channels, the larger counts.
pub const TS_POSE_COMBINE_LARGER: TsPoseCombine = 1;

/// A NUL-terminated UTF-8 string argument.
///
/// # Safety
/// A non-null `p` must point to a NUL-terminated string.
unsafe fn text<'a>(p: *const c_char, field: &'static str) -> Result<&'a str, Fail> {
    if p.is_null() {
        return Err(Fail::Null(field));
    }
    CStr::from_ptr(p).to_str().map_err(|_| Error::InvalidConfig { field, reason: "is not UTF-8".into() }.into())
}

/// Reads the URDF document `xml` (NUL-terminated) and stores the model in `*out` (NULL on
/// failure). Returns `TS_OK`, `TS_ERR_NULL` or `TS_ERR_INVALID_CONFIG` (the message names the
/// joint or link).
///
/// # Safety
/// `xml` must be NULL or a NUL-terminated string; `out` NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn ts_multibody_from_urdf(xml: *const c_char, out: *mut *mut TsMultibody) -> TsStatus {
    construct("ts_multibody_from_urdf", out, || {
        Ok(TsMultibody { inner: Arc::new(Multibody::from_urdf_str(text(xml, "xml")?)?) })
    })
}

/// Releases a model from `ts_multibody_from_urdf` (NULL: nothing). Maps built from it stay valid.
///
/// # Safety
/// `h` must be NULL or a handle not yet freed.
#[no_mangle]
pub unsafe extern "C" fn ts_multibody_free(h: *mut TsMultibody) {
    free(h)
}

/// The number of moving joints into `*out`.
///
/// # Safety
/// The pointers must be NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn ts_multibody_dof(h: *const TsMultibody, out: *mut usize) -> TsStatus {
    get("ts_multibody_dof", h, out, |h| Ok(h.inner.dof()))
}

/// The pose of the frame (URDF link) `frame` at joint positions `q` (`len = dof`): the world
/// position [m] of the point `offset` [m] (3 values in the frame) into `position` (3 values) and
/// the frame's axes into `rotation` (3 × 3 row-major, its columns the axes in world coordinates).
///
/// # Safety
/// The pointers must be NULL or valid for the lengths given.
#[no_mangle]
pub unsafe extern "C" fn ts_multibody_frame_pose(
    h: *const TsMultibody,
    frame: *const c_char,
    q: *const f64,
    dof: usize,
    offset: *const f64,
    position: *mut f64,
    rotation: *mut f64,
) -> TsStatus {
    guard("ts_multibody_frame_pose", || {
        let (model, q, id, offset) = frame_args(h, frame, q, dof, offset)?;
        let (position, rotation) = (non_null(position, "position")?, non_null(rotation, "rotation")?);
        let pose = model.frame_pose(q, id, offset);
        std::slice::from_raw_parts_mut(position, 3).copy_from_slice(&pose.position);
        std::slice::from_raw_parts_mut(rotation, 9).copy_from_slice(pose.rotation.as_flattened());
        Ok(TS_OK)
    })
}

/// The 6 × dof Jacobian of that pose into `jacobian` (row-major, `len = 6·dof`): rows 0-2 the
/// point's linear velocity [m/s per joint unit/s], rows 3-5 the frame's angular velocity [rad/s
/// per joint unit/s], both in world axes (Pinocchio's `LOCAL_WORLD_ALIGNED`, linear rows first).
///
/// # Safety
/// The pointers must be NULL or valid for the lengths given.
#[no_mangle]
pub unsafe extern "C" fn ts_multibody_frame_jacobian(
    h: *const TsMultibody,
    frame: *const c_char,
    q: *const f64,
    dof: usize,
    offset: *const f64,
    jacobian: *mut f64,
    len: usize,
) -> TsStatus {
    guard("ts_multibody_frame_jacobian", || {
        let (model, q, id, offset) = frame_args(h, frame, q, dof, offset)?;
        check_len("len", 6 * dof, len)?;
        let out = std::slice::from_raw_parts_mut(non_null(jacobian, "jacobian")?, len);
        model.frame_pose_jacobian(q, id, offset, out);
        Ok(TS_OK)
    })
}

/// The checked arguments of a frame query.
unsafe fn frame_args<'a>(
    h: *const TsMultibody,
    frame: *const c_char,
    q: *const f64,
    dof: usize,
    offset: *const f64,
) -> Result<(&'a Multibody, &'a [f64], trajscale::FrameId, [f64; 3]), Fail> {
    let model = &deref(h, "h")?.inner;
    check_len("dof", model.dof(), dof)?;
    let q = slice(q, dof, "q")?;
    finite("q", q)?;
    let offset = slice(offset, 3, "offset")?;
    finite("offset", offset)?;
    let id = model.frame(text(frame, "frame")?)?;
    Ok((model, q, id, [offset[0], offset[1], offset[2]]))
}

/// Fails with a non-finite error naming `field` at the first NaN or infinity.
fn finite(field: &'static str, values: &[f64]) -> Result<(), Fail> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite { field, index }.into()),
        None => Ok(()),
    }
}

/// Builds the pose map of `frame` (its position at `offset`, 3 values [m]) on model `h`, 1°
/// counting as `angle_scale` [mm] (> 0), the parts combined by `combine`; stores it in `*out`.
///
/// # Safety
/// The pointers must be NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn ts_pose_map_new(
    h: *const TsMultibody,
    frame: *const c_char,
    offset: *const f64,
    angle_scale: f64,
    combine: TsPoseCombine,
    out: *mut *mut TsPoseMap,
) -> TsStatus {
    construct("ts_pose_map_new", out, || {
        let model = deref(h, "h")?.inner.clone();
        let offset = slice(offset, 3, "offset")?;
        let combine = match combine {
            TS_POSE_COMBINE_NORM => PoseCombine::Norm,
            TS_POSE_COMBINE_LARGER => PoseCombine::Larger,
            other => {
                return Err(Error::InvalidConfig { field: "combine", reason: format!("unknown value {other}") }.into())
            }
        };
        let length = length_per_radian(angle_scale)?;
        let inner =
            FramePoseMap::new(model, text(frame, "frame")?, [offset[0], offset[1], offset[2]], length, combine)?;
        Ok(TsPoseMap { inner })
    })
}

/// Releases a pose map (NULL: nothing).
///
/// # Safety
/// `map` must be NULL or a handle not yet freed.
#[no_mangle]
pub unsafe extern "C" fn ts_pose_map_free(map: *mut TsPoseMap) {
    free(map)
}

/// A `TsTaskMapFn`: the pose map's point (`dim` = 12) for joints `q` (`len = dof`), with `user`
/// the `TsPoseMap`. Writes NaN into `p` if a length does not match. Allocates nothing.
///
/// # Safety
/// `q` and `p` valid for their lengths; `user` a `TsPoseMap` (or NULL: nothing is written).
#[no_mangle]
pub unsafe extern "C" fn ts_pose_map_point(q: *const f64, dof: usize, p: *mut f64, dim: usize, user: *mut c_void) {
    if let Some(map) = (user as *const TsPoseMap).as_ref() {
        map_point(&map.inner, q, dof, p, dim);
    }
}

/// The pose error between two points `a`, `b` of a pose map (`len = dim = 12` each): its
/// position part [m] into `*position`, its angle [rad] into `*angle` and the combined distance
/// [m] into `*distance` (an error of `100·distance/scale` %).
///
/// # Safety
/// The pointers must be NULL or valid for the lengths given.
#[no_mangle]
pub unsafe extern "C" fn ts_pose_map_error(
    map: *const TsPoseMap,
    a: *const f64,
    b: *const f64,
    dim: usize,
    position: *mut f64,
    angle: *mut f64,
    distance: *mut f64,
) -> TsStatus {
    guard("ts_pose_map_error", || {
        let map = &deref(map, "map")?.inner;
        check_len("dim", 12, dim)?;
        let (a, b) = (slice(a, dim, "a")?, slice(b, dim, "b")?);
        let (position, angle, distance) =
            (deref_mut(position, "position")?, deref_mut(angle, "angle")?, deref_mut(distance, "distance")?);
        (*position, *angle) = map.errors(a, b);
        *distance = map.distance(a, b);
        Ok(TS_OK)
    })
}

/// Builds a tracking scaler on the spline of `ts_tracking_new_spline` (the same arguments) whose
/// error is the pose error of `map` (`dof` its model's): `e = 100·d / error_scale` [%] with `d`
/// the map's combined distance [m] (so `error_scale = 0.001` gives mm). The map is copied.
///
/// # Safety
/// Each pointer must be NULL or valid for the lengths given.
#[no_mangle]
pub unsafe extern "C" fn ts_tracking_new_spline_pose(
    times: *const f64,
    points: *const f64,
    n: usize,
    dof: usize,
    boundary: TsBoundary,
    cfg: *const TsScalerConfig,
    map: *const TsPoseMap,
    error_scale: f64,
    nearest: *const TsNearestConfig,
    out: *mut *mut TsTrackingScaler,
) -> TsStatus {
    new_tracking("ts_tracking_new_spline_pose", cfg, error_scale, nearest, out, || {
        let map = &deref(map, "map")?.inner;
        check_len("dof", map.dof(), dof)?;
        Ok((spline(times, points, n, dof, boundary)?, Box::new(map.clone())))
    })
}

/// Builds the rotation map of `frame` on model `h` (for `TsCapsConfig.rotation_map`); stores it
/// in `*out`.
///
/// # Safety
/// The pointers must be NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn ts_frame_rotation_new(
    h: *const TsMultibody,
    frame: *const c_char,
    out: *mut *mut TsFrameRotation,
) -> TsStatus {
    construct("ts_frame_rotation_new", out, || {
        Ok(TsFrameRotation { inner: FrameRotation::new(deref(h, "h")?.inner.clone(), text(frame, "frame")?)? })
    })
}

/// Releases a rotation map (NULL: nothing).
///
/// # Safety
/// `map` must be NULL or a handle not yet freed.
#[no_mangle]
pub unsafe extern "C" fn ts_frame_rotation_free(map: *mut TsFrameRotation) {
    free(map)
}

/// A `TsTaskMapFn`: the rotation map's point (`dim` = 9) for joints `q` (`len = dof`), with
/// `user` the `TsFrameRotation`. Writes NaN into `p` if a length does not match.
///
/// # Safety
/// `q` and `p` valid for their lengths; `user` a `TsFrameRotation` (or NULL: nothing is written).
#[no_mangle]
pub unsafe extern "C" fn ts_frame_rotation_point(
    q: *const f64,
    dof: usize,
    p: *mut f64,
    dim: usize,
    user: *mut c_void,
) {
    if let Some(map) = (user as *const TsFrameRotation).as_ref() {
        map_point(&map.inner, q, dof, p, dim);
    }
}

/// `map`'s point into `p`, or NaN there if a length does not match (a callback cannot fail).
unsafe fn map_point(map: &impl TaskMap, q: *const f64, dof: usize, p: *mut f64, dim: usize) {
    if p.is_null() || q.is_null() {
        return;
    }
    let out = std::slice::from_raw_parts_mut(p, dim);
    if dof != map.dof() || dim != map.dim() {
        out.fill(f64::NAN);
        return;
    }
    map.point(std::slice::from_raw_parts(q, dof), out);
}
