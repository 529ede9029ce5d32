//! Pose kinematics of a frame: its world placement (position and rotation) and its 6 × dof
//! world-aligned Jacobian, rotation helpers (quaternions `[x, y, z, w]`, RPY, rotation vectors,
//! slerp), and the task maps of a pose error and of a frame's rotation.
//!
//! Convention (Pinocchio's `LOCAL_WORLD_ALIGNED`): the Jacobian maps `q̇` to the twist
//! `(v, ω)` of the frame, *linear rows first*: `v` [m/s] is the velocity of the tool point (the
//! frame's origin moved by `offset`), `ω` [rad/s] the frame's angular velocity, both in the
//! world's axes.

use std::sync::Arc;

use super::spatial::{cross, dot, mat_mul, mul, rpy_rotation, tmul, Mat3, Pose, Vec3};
use super::{FrameId, JointKind, Multibody};
use crate::error::{check_finite, check_positive, Error, Result};
use crate::metric::TaskMap;
use crate::robot::Dynamics;

/// The world placement of a frame: the tool point's position and the frame's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePose {
    /// Position [m] of the point at the offset in the frame, in the world.
    pub position: [f64; 3],
    /// The frame's axes (columns) in world coordinates, row-major: `p_world = R·p_frame + position`.
    pub rotation: [[f64; 3]; 3],
}

impl FramePose {
    /// The rotation as a unit quaternion `[x, y, z, w]` (`w ≥ 0`).
    pub fn quaternion(&self) -> [f64; 4] {
        quaternion_from_rotation(&self.rotation)
    }
}

impl Multibody {
    /// The placement of `frame` at joint positions `q` (`len = dof`), its position taken at the
    /// point `offset` [m] in the frame's coordinates. Allocates nothing. Unchecked like
    /// [`Multibody::frame_position`].
    pub fn frame_pose(&self, q: &[f64], frame: FrameId, offset: [f64; 3]) -> FramePose {
        self.pose_kinematics(q, frame, offset, None)
    }

    /// The 6 × dof Jacobian (row-major into `out`, `len = 6·dof`) of [`Multibody::frame_pose`]:
    /// rows 0-2 the tool point's linear velocity [m/s per joint unit/s], rows 3-5 the frame's
    /// angular velocity [rad/s per joint unit/s], both in world axes (Pinocchio's
    /// `LOCAL_WORLD_ALIGNED`). Rows 0-2 are [`Multibody::frame_jacobian`]. Allocates nothing.
    pub fn frame_pose_jacobian(&self, q: &[f64], frame: FrameId, offset: [f64; 3], out: &mut [f64]) {
        self.pose_kinematics(q, frame, offset, Some(out));
    }

    /// The world position [m] of the point at `offset` [m] in `frame` at `q` (`len = dof`), the
    /// point alone: each joint moves the point (`p ← P·Rot(a, q)·p`, Rodrigues' formula) and no
    /// rotation matrix is composed, about a third of [`Multibody::frame_pose`]'s work. Allocates
    /// nothing; unchecked like [`Multibody::frame_position`], which it computes.
    pub(super) fn point_position(&self, q: &[f64], frame: FrameId, offset: Vec3) -> Vec3 {
        let f = &self.frames[frame.0];
        let mut p = f.placement.point(offset);
        let mut slot = f.slot;
        while slot > 0 {
            let body = &self.bodies[slot - 1];
            let ([x, y, z], [ax, ay, az], value) = (p, body.axis, body.position(q));
            let moved = match body.kind {
                // Rot(a, θ)·p = c·p + s·(a × p) + (1 − c)(a·p)·a, written out (a third fewer
                // instructions than through the vector helpers).
                JointKind::Revolute => {
                    let (s, c) = value.sin_cos();
                    let along = (1.0 - c) * (ax * x + ay * y + az * z);
                    [
                        c * x + s * (ay * z - az * y) + along * ax,
                        c * y + s * (az * x - ax * z) + along * ay,
                        c * z + s * (ax * y - ay * x) + along * az,
                    ]
                }
                JointKind::Prismatic => [x + value * ax, y + value * ay, z + value * az],
            };
            p = body.placement.point(moved);
            slot = body.parent;
        }
        p
    }

    /// Walks from the frame to the root, composing the joint transforms, and fills the Jacobian's
    /// columns in the frame's own axes on the way (no per-body buffer); rotates them into the
    /// world's axes at the end.
    pub(super) fn pose_kinematics(
        &self,
        q: &[f64],
        frame: FrameId,
        offset: Vec3,
        jacobian: Option<&mut [f64]>,
    ) -> FramePose {
        let f = &self.frames[frame.0];
        let n = self.joint_names.len();
        // The tool frame in the current body's frame.
        let mut x = Pose { rot: f.placement.rot, pos: f.placement.point(offset) };
        let mut jac = jacobian;
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        let mut slot = f.slot;
        while slot > 0 {
            let body = &self.bodies[slot - 1];
            if let Some(j) = jac.as_deref_mut() {
                // The joint's axis passes through the body frame's origin; a mimic joint moves
                // `multiplier` times its coordinate.
                let (v, w) = match body.kind {
                    JointKind::Revolute => (cross(body.axis, x.pos), body.axis),
                    JointKind::Prismatic => (body.axis, [0.0; 3]),
                };
                let (v, w) = (tmul(&x.rot, v), tmul(&x.rot, w));
                for r in 0..3 {
                    j[r * n + body.coord] += body.multiplier * v[r];
                    j[(r + 3) * n + body.coord] += body.multiplier * w[r];
                }
            }
            x = body.pose(body.position(q)).compose(&x);
            slot = body.parent;
        }
        if let Some(j) = jac {
            for k in 0..n {
                let v = mul(&x.rot, [j[k], j[n + k], j[2 * n + k]]);
                let w = mul(&x.rot, [j[3 * n + k], j[4 * n + k], j[5 * n + k]]);
                for r in 0..3 {
                    j[r * n + k] = v[r];
                    j[(r + 3) * n + k] = w[r];
                }
            }
        }
        FramePose { position: x.pos, rotation: x.rot }
    }
}

/// The unit quaternion `[x, y, z, w]` (`w ≥ 0`) of a rotation matrix (Shepperd's method: the
/// largest of the four candidates, so no cancellation).
pub fn quaternion_from_rotation(r: &[[f64; 3]; 3]) -> [f64; 4] {
    let trace = r[0][0] + r[1][1] + r[2][2];
    let q = if trace > r[0][0].max(r[1][1]).max(r[2][2]) {
        let s = 2.0 * (1.0 + trace).sqrt();
        [(r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s, 0.25 * s]
    } else if r[0][0] >= r[1][1] && r[0][0] >= r[2][2] {
        let s = 2.0 * (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt();
        [0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s, (r[2][1] - r[1][2]) / s]
    } else if r[1][1] >= r[2][2] {
        let s = 2.0 * (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt();
        [(r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s, (r[0][2] - r[2][0]) / s]
    } else {
        let s = 2.0 * (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt();
        [(r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s, (r[1][0] - r[0][1]) / s]
    };
    let sign = if q[3] < 0.0 { -1.0 } else { 1.0 };
    let norm = sign * (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    q.map(|c| c / norm)
}

/// The rotation of the quaternion `[x, y, z, w]` (normalized here); an error names `field` if it
/// is not finite or is zero.
pub fn rotation_from_quaternion(field: &'static str, q: [f64; 4]) -> Result<[[f64; 3]; 3]> {
    check_finite(field, &q)?;
    let norm = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if !(norm > 1e-9) {
        return Err(Error::invalid(field, "a quaternion [x, y, z, w] must not be zero"));
    }
    let [x, y, z, w] = q.map(|c| c / norm);
    Ok([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
    ])
}

/// The fixed-axis roll-pitch-yaw rotation `Rz(yaw)·Ry(pitch)·Rx(roll)` [rad] (URDF's, ROS's).
pub fn rotation_from_rpy(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    rpy_rotation(rpy)
}

/// The rotation vector (axis × angle [rad], angle in `[0, π]`) of `r`: the logarithm map.
pub fn rotation_vector(r: &[[f64; 3]; 3]) -> [f64; 3] {
    // sin θ · axis, and cos θ, from the skew and the trace.
    let s = [0.5 * (r[2][1] - r[1][2]), 0.5 * (r[0][2] - r[2][0]), 0.5 * (r[1][0] - r[0][1])];
    let sin = dot(s, s).sqrt();
    let cos = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0);
    let angle = sin.atan2(cos);
    if cos > -0.9 {
        // θ / sin θ is well conditioned here (1 at θ = 0).
        let k = if sin > 1e-300 { angle / sin } else { 1.0 };
        return s.map(|c| k * c);
    }
    // Near π the skew vanishes: the axis from the symmetric part `(R + Rᵀ)/2 − cos θ·1 =
    // (1 − cos θ)·a·aᵀ`, its sign from the skew.
    let d = [0, 1, 2].map(|i| r[i][i] - cos);
    let i = if d[0] >= d[1] && d[0] >= d[2] {
        0
    } else if d[1] >= d[2] {
        1
    } else {
        2
    };
    let mut axis = [0, 1, 2].map(|j| 0.5 * (r[i][j] + r[j][i]) - if i == j { cos } else { 0.0 });
    let norm = dot(axis, axis).sqrt();
    axis = axis.map(|c| c / norm);
    if dot(axis, s) < 0.0 {
        axis = axis.map(|c| -c);
    }
    axis.map(|c| angle * c)
}

/// The angle [rad] in `[0, π]` of the rotation taking `a` to `b` (`aᵀ·b`).
pub fn rotation_angle(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> f64 {
    let v = rotation_vector(&relative(a, b));
    dot(v, v).sqrt()
}

/// `aᵀ·b`.
fn relative(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, o) in row.iter_mut().enumerate() {
            *o = (0..3).map(|k| a[k][i] * b[k][j]).sum();
        }
    }
    out
}

/// The world-frame rotation vector of `target·currentᵀ` [rad]: the angular step that turns
/// `current` into `target`.
pub(crate) fn orientation_error(target: &Mat3, current: &Mat3) -> Vec3 {
    let mut ct = [[0.0; 3]; 3];
    for (i, row) in ct.iter_mut().enumerate() {
        for (j, o) in row.iter_mut().enumerate() {
            *o = current[j][i];
        }
    }
    rotation_vector(&mat_mul(target, &ct))
}

/// Spherical linear interpolation between unit quaternions `a` and `b` `[x, y, z, w]` at
/// `t ∈ [0, 1]`, along the shorter arc.
pub fn slerp(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    let mut cos = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    let b = if cos < 0.0 {
        cos = -cos;
        b.map(|c| -c)
    } else {
        b
    };
    let (wa, wb) = if cos > 1.0 - 1e-12 {
        (1.0 - t, t)
    } else {
        let angle = cos.min(1.0).acos();
        let sin = angle.sin();
        (((1.0 - t) * angle).sin() / sin, (t * angle).sin() / sin)
    };
    let q = [0, 1, 2, 3].map(|k| wa * a[k] + wb * b[k]);
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    q.map(|c| c / norm)
}

/// The length [m] an angle of 1 rad counts as when 1° counts as `angle_scale` [mm] (finite, > 0;
/// the `[error]` table's `angle_scale`): `angle_scale · 10⁻³ · 180/π`.
pub fn length_per_radian(angle_scale: f64) -> Result<f64> {
    check_positive("angle_scale", angle_scale)?;
    Ok(angle_scale * 1e-3 * 180.0 / std::f64::consts::PI)
}

/// How a [`FramePoseMap`] combines the position and the orientation errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseCombine {
    /// `d = √(‖Δp‖² + (L·θ)²)`: one distance [m].
    Norm,
    /// `d = max(‖Δp‖, L·θ)`: two channels, the larger one counts.
    Larger,
}

/// The pose of a frame as a [`TaskMap`] of dimension 12 for a pose error: the tool point [m]
/// then the frame's rotation matrix (row-major) times `L/√2`, where `L` [m/rad] is the length an
/// angle counts as. Its distance (see [`PoseCombine`]) uses the angle `θ` [rad] between the two
/// rotations; the plain Euclidean distance of the points (the nearest-point search's) is the
/// chordal `√(‖Δp‖² + (2L·sin(θ/2))²)`, the same to second order in `θ`.
#[derive(Debug, Clone)]
pub struct FramePoseMap {
    model: Arc<Multibody>,
    frame: FrameId,
    offset: [f64; 3],
    length_per_radian: f64,
    combine: PoseCombine,
}

impl FramePoseMap {
    /// The pose of the frame called `frame`, its position at `offset` [m]; an angle of 1 rad
    /// counts as `length_per_radian` [m] (> 0; see [`length_per_radian`]).
    pub fn new(
        model: Arc<Multibody>,
        frame: &str,
        offset: [f64; 3],
        length_per_radian: f64,
        combine: PoseCombine,
    ) -> Result<Self> {
        check_finite("offset", &offset)?;
        check_positive("length_per_radian", length_per_radian)?;
        let frame = model.frame(frame)?;
        Ok(Self { model, frame, offset, length_per_radian, combine })
    }

    /// The length [m] an angle of 1 rad counts as.
    pub fn length_per_radian(&self) -> f64 {
        self.length_per_radian
    }

    /// The position part [m] and the rotation (scaled back) of a point of this map.
    fn split(&self, p: &[f64]) -> (Vec3, Mat3) {
        let k = std::f64::consts::SQRT_2 / self.length_per_radian;
        let r = [0, 1, 2].map(|i| [0, 1, 2].map(|j| k * p[3 + 3 * i + j]));
        ([p[0], p[1], p[2]], r)
    }

    /// The position error [m] and the orientation error [rad] between two points of this map.
    pub fn errors(&self, a: &[f64], b: &[f64]) -> (f64, f64) {
        let ((pa, ra), (pb, rb)) = (self.split(a), self.split(b));
        (crate::metric::distance(&pa, &pb), rotation_angle(&ra, &rb))
    }
}

impl TaskMap for FramePoseMap {
    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn dim(&self) -> usize {
        12
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        let pose = self.model.frame_pose(q, self.frame, self.offset);
        out[..3].copy_from_slice(&pose.position);
        let k = self.length_per_radian / std::f64::consts::SQRT_2;
        for (o, r) in out[3..].iter_mut().zip(pose.rotation.as_flattened()) {
            *o = k * r;
        }
    }
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let (position, angle) = self.errors(a, b);
        if position.is_nan() || angle.is_nan() {
            return f64::NAN;
        }
        let angle = self.length_per_radian * angle;
        match self.combine {
            PoseCombine::Norm => position.hypot(angle),
            PoseCombine::Larger => position.max(angle),
        }
    }
}

/// The rotation of a frame as a [`TaskMap`] of dimension 9 (the rotation matrix row-major,
/// divided by √2), so that `‖d(point)/dt‖` is the frame's angular speed [rad/s]: the map of
/// [`crate::SpeedCaps::tool_angular_speed`].
#[derive(Debug, Clone)]
pub struct FrameRotation {
    model: Arc<Multibody>,
    frame: FrameId,
}

impl FrameRotation {
    /// The rotation of the frame called `frame`.
    pub fn new(model: Arc<Multibody>, frame: &str) -> Result<Self> {
        let frame = model.frame(frame)?;
        Ok(Self { model, frame })
    }
}

impl TaskMap for FrameRotation {
    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn dim(&self) -> usize {
        9
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        let pose = self.model.frame_pose(q, self.frame, [0.0; 3]);
        for (o, r) in out.iter_mut().zip(pose.rotation.as_flattened()) {
            *o = r / std::f64::consts::SQRT_2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        a.iter().flatten().zip(b.iter().flatten()).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn quaternions_and_rotation_vectors_round_trip_against_rodrigues() {
        let axis = {
            let a = [0.3, -0.5, 0.8];
            let n = dot(a, a).sqrt();
            a.map(|c| c / n)
        };
        for angle in [0.0, 1e-9, 0.3, 2.0, 3.0, std::f64::consts::PI - 1e-7, std::f64::consts::PI] {
            let r = super::super::spatial::axis_rotation(axis, angle);
            let q = quaternion_from_rotation(&r);
            // The quaternion of a rotation by θ about a: (a·sin(θ/2), cos(θ/2)).
            let (s, c) = (angle / 2.0).sin_cos();
            for k in 0..3 {
                assert!((q[k] - axis[k] * s).abs() < 1e-12, "{angle} {q:?}");
            }
            assert!((q[3] - c).abs() < 1e-12);
            assert!(close(&rotation_from_quaternion("q", q).unwrap(), &r, 1e-12));
            let v = rotation_vector(&r);
            for k in 0..3 {
                assert!((v[k] - angle * axis[k]).abs() < 1e-7, "{angle} {v:?}");
            }
        }
    }

    #[test]
    fn slerp_turns_at_a_constant_rate_about_one_axis() {
        let a = quaternion_from_rotation(&super::super::spatial::axis_rotation([0.0, 0.0, 1.0], 0.2));
        let b = quaternion_from_rotation(&super::super::spatial::axis_rotation([0.0, 0.0, 1.0], 1.4));
        for t in [0.0, 0.25, 0.5, 1.0] {
            let r = rotation_from_quaternion("q", slerp(a, b, t)).unwrap();
            let v = rotation_vector(&r);
            assert!((v[2] - (0.2 + 1.2 * t)).abs() < 1e-12 && v[0].abs() < 1e-12 && v[1].abs() < 1e-12);
        }
    }
}
