//! Spatial algebra (Featherstone) with 3×3 rotations and translations: poses, motion and force
//! vectors, rigid-body inertias.
//!
//! A motion is `(ω, v)`: angular velocity and the linear velocity of the frame's origin; a force is
//! `(n, f)`: moment about the frame's origin and force. Both are expressed in one body's frame.

/// A 3-vector.
pub(crate) type Vec3 = [f64; 3];
/// A 3×3 matrix, row-major.
pub(crate) type Mat3 = [[f64; 3]; 3];

pub(crate) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(crate) fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale(s: f64, a: Vec3) -> Vec3 {
    [s * a[0], s * a[1], s * a[2]]
}

pub(crate) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// `m·v`.
pub(crate) fn mul(m: &Mat3, v: Vec3) -> Vec3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// `mᵀ·v`.
pub(crate) fn tmul(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// `a·b`.
pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (row, a_row) in out.iter_mut().zip(a) {
        for (j, o) in row.iter_mut().enumerate() {
            *o = a_row[0] * b[0][j] + a_row[1] * b[1][j] + a_row[2] * b[2][j];
        }
    }
    out
}

/// `r·m·rᵀ` (any `m`): a tensor given in a frame whose axes are `r`'s columns, in the outer coordinates.
pub(crate) fn rotate_tensor(r: &Mat3, m: &Mat3) -> Mat3 {
    let rm = mat_mul(r, m);
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, o) in row.iter_mut().enumerate() {
            *o = dot(rm[i], r[j]);
        }
    }
    out
}

/// Rotation by `angle` [rad] about the unit `axis` (Rodrigues).
pub(crate) fn axis_rotation(axis: Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let [x, y, z] = axis;
    [
        [c + t * x * x, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, c + t * y * y, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, c + t * z * z],
    ]
}

/// The eigenvalues of a symmetric `m`, ascending (closed form: Smith, "Eigenvalues of a
/// symmetric 3 × 3 matrix", Commun. ACM 4(4), 1961).
pub(crate) fn symmetric_eigenvalues(m: &Mat3) -> [f64; 3] {
    let off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    if off == 0.0 {
        let mut d = [m[0][0], m[1][1], m[2][2]];
        d.sort_by(f64::total_cmp);
        return d;
    }
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let p2 = (m[0][0] - q).powi(2) + (m[1][1] - q).powi(2) + (m[2][2] - q).powi(2) + 2.0 * off;
    let p = (p2 / 6.0).sqrt();
    // B = (m − q·1)/p has eigenvalues 2·cos(φ + 2πk/3), det(B)/2 = cos(3φ).
    let b = |i: usize, j: usize| (m[i][j] - if i == j { q } else { 0.0 }) / p;
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1)) - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
        + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let high = q + 2.0 * p * phi.cos();
    let low = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    [low, 3.0 * q - high - low, high]
}

/// The URDF's fixed-axis roll-pitch-yaw rotation `Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub(crate) fn rpy_rotation([roll, pitch, yaw]: Vec3) -> Mat3 {
    let rx = axis_rotation([1.0, 0.0, 0.0], roll);
    let ry = axis_rotation([0.0, 1.0, 0.0], pitch);
    let rz = axis_rotation([0.0, 0.0, 1.0], yaw);
    mat_mul(&rz, &mat_mul(&ry, &rx))
}

/// A frame's placement in another: its axes `rot` (columns) and origin `pos` [m], both in the
/// other frame's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    pub rot: Mat3,
    pub pos: Vec3,
}

impl Pose {
    pub const IDENTITY: Pose = Pose { rot: IDENTITY, pos: [0.0; 3] };

    /// `self ∘ child`: the placement of a frame given in `self`'s frame.
    pub fn compose(&self, child: &Pose) -> Pose {
        Pose { rot: mat_mul(&self.rot, &child.rot), pos: self.point(child.pos) }
    }

    /// A point given in this frame, in the outer frame's coordinates [m].
    pub fn point(&self, p: Vec3) -> Vec3 {
        add(self.pos, mul(&self.rot, p))
    }

    /// A motion of the outer frame, re-expressed in this frame (at this frame's origin).
    pub fn motion_in(&self, m: &Motion) -> Motion {
        Motion { w: tmul(&self.rot, m.w), v: tmul(&self.rot, add(m.v, cross(m.w, self.pos))) }
    }

    /// A force in this frame, re-expressed in the outer frame (about the outer origin).
    pub fn force_out(&self, f: &Force) -> Force {
        let lin = mul(&self.rot, f.f);
        Force { n: add(mul(&self.rot, f.n), cross(self.pos, lin)), f: lin }
    }
}

/// A spatial motion vector: angular velocity `w` and linear velocity `v` of the frame origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motion {
    pub w: Vec3,
    pub v: Vec3,
}

impl Motion {
    pub const ZERO: Motion = Motion { w: [0.0; 3], v: [0.0; 3] };

    pub fn add(&self, o: &Motion) -> Motion {
        Motion { w: add(self.w, o.w), v: add(self.v, o.v) }
    }

    pub fn scaled(&self, s: f64) -> Motion {
        Motion { w: scale(s, self.w), v: scale(s, self.v) }
    }

    /// The motion cross product `self × m`.
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion { w: cross(self.w, m.w), v: add(cross(self.w, m.v), cross(self.v, m.w)) }
    }

    /// The force cross product `self ×* f`.
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { n: add(cross(self.w, f.n), cross(self.v, f.f)), f: cross(self.w, f.f) }
    }
}

/// A spatial force: moment `n` about the frame origin and force `f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Force {
    pub n: Vec3,
    pub f: Vec3,
}

impl Force {
    pub const ZERO: Force = Force { n: [0.0; 3], f: [0.0; 3] };

    pub fn add(&self, o: &Force) -> Force {
        Force { n: add(self.n, o.n), f: add(self.f, o.f) }
    }

    pub fn scaled(&self, s: f64) -> Force {
        Force { n: scale(s, self.n), f: scale(s, self.f) }
    }

    /// The power-like pairing `m·f`.
    pub fn dot(&self, m: &Motion) -> f64 {
        dot(self.n, m.w) + dot(self.f, m.v)
    }
}

/// A rigid body's inertia in a frame: mass [kg], first moment `h = m·c` [kg·m] and the rotational
/// inertia about the frame's origin `io` [kg·m²].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Inertia {
    pub mass: f64,
    pub h: Vec3,
    pub io: Mat3,
}

impl Inertia {
    pub const ZERO: Inertia = Inertia { mass: 0.0, h: [0.0; 3], io: [[0.0; 3]; 3] };

    /// A body of `mass` [kg] with its centre of mass at `com` [m] and rotational inertia `ic`
    /// about the centre of mass [kg·m²].
    pub fn new(mass: f64, com: Vec3, ic: &Mat3) -> Inertia {
        let c2 = dot(com, com);
        let mut io = *ic;
        for (i, row) in io.iter_mut().enumerate() {
            for (j, o) in row.iter_mut().enumerate() {
                *o += mass * (if i == j { c2 } else { 0.0 } - com[i] * com[j]);
            }
        }
        Inertia { mass, h: scale(mass, com), io }
    }

    /// `true` when the body has neither mass nor rotational inertia.
    pub fn is_zero(&self) -> bool {
        self.mass == 0.0 && self.io.iter().flatten().all(|v| *v == 0.0)
    }

    pub fn add(&self, o: &Inertia) -> Inertia {
        let mut io = self.io;
        for (row, o_row) in io.iter_mut().zip(&o.io) {
            for (x, y) in row.iter_mut().zip(o_row) {
                *x += y;
            }
        }
        Inertia { mass: self.mass + o.mass, h: add(self.h, o.h), io }
    }

    /// The momentum `I·m`.
    pub fn apply(&self, m: &Motion) -> Force {
        Force { n: add(mul(&self.io, m.w), cross(self.h, m.v)), f: sub(scale(self.mass, m.v), cross(self.h, m.w)) }
    }

    /// This inertia (given in a frame placed at `pose`) expressed in the outer frame:
    /// `io' = R·io·Rᵀ − (p·h'ᵀ + h'·pᵀ − 2(h'·p)·1) + m(|p|²·1 − p·pᵀ)` with `h' = R·h`.
    pub fn expressed_out(&self, pose: &Pose) -> Inertia {
        let hr = mul(&pose.rot, self.h);
        let p = pose.pos;
        let mut io = rotate_symmetric(&pose.rot, &self.io);
        let (hp, pp) = (dot(hr, p), dot(p, p));
        let mp = scale(self.mass, p);
        for i in 0..3 {
            for j in i..3 {
                let diagonal = if i == j { 2.0 * hp + self.mass * pp } else { 0.0 };
                io[i][j] += diagonal - p[i] * hr[j] - hr[i] * p[j] - mp[i] * p[j];
                io[j][i] = io[i][j];
            }
        }
        Inertia { mass: self.mass, h: add(hr, mp), io }
    }
}

/// An articulated-body inertia (Featherstone ch. 7): the symmetric 6×6 map from a motion
/// `(ω, v)` to a force `(n, f) = (A·ω + B·v, Bᵀ·ω + C·v)`, `A`, `C` symmetric 3×3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Articulated {
    pub a: Mat3,
    pub b: Mat3,
    pub c: Mat3,
}

/// `mᵀ`.
pub(crate) fn transpose(m: &Mat3) -> Mat3 {
    [[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]]
}

impl Articulated {
    /// A rigid body's inertia as a 6×6 map: `A = I_o`, `B = [h]×`, `C = m·1`.
    pub fn rigid(i: &Inertia) -> Articulated {
        let [x, y, z] = i.h;
        let m = i.mass;
        Articulated {
            a: i.io,
            b: [[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]],
            c: [[m, 0.0, 0.0], [0.0, m, 0.0], [0.0, 0.0, m]],
        }
    }

    /// The force `I·m`.
    pub fn apply(&self, m: &Motion) -> Force {
        Force { n: add(mul(&self.a, m.w), mul(&self.b, m.v)), f: add(tmul(&self.b, m.w), mul(&self.c, m.v)) }
    }

    /// `self += o − u·uᵀ / d` for a force-like `u` (ABA: a child's inertia with its joint's share
    /// removed, `Iᵃ`); the symmetric blocks' upper triangles computed, mirrored.
    pub fn add_reduced(&mut self, o: &Articulated, u: &Force, d: f64) {
        let (n, f) = (u.n, u.f);
        let (n_d, f_d) = (scale(1.0 / d, n), scale(1.0 / d, f));
        for i in 0..3 {
            for j in i..3 {
                self.a[i][j] += o.a[i][j] - n_d[i] * n[j];
                self.a[j][i] = self.a[i][j];
                self.c[i][j] += o.c[i][j] - f_d[i] * f[j];
                self.c[j][i] = self.c[i][j];
            }
            for ((b, o), f) in self.b[i].iter_mut().zip(&o.b[i]).zip(f) {
                *b += o - n_d[i] * f;
            }
        }
    }
}

/// `r·m·rᵀ` for a symmetric `m`: the upper triangle computed, mirrored.
fn rotate_symmetric(r: &Mat3, m: &Mat3) -> Mat3 {
    let rm = mat_mul(r, m);
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let v = dot(rm[i], r[j]);
            out[i][j] = v;
            out[j][i] = v;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_eigenvalues_of_a_rotated_diagonal() {
        let r = rpy_rotation([0.3, -0.7, 1.1]);
        for d in [[1.0, 2.0, 3.0], [-3.5e-8, 0.02, 0.03], [0.5, 0.5, 2.0], [1.0, 1.0, 1.0]] {
            let m = rotate_tensor(&r, &[[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]);
            let e = symmetric_eigenvalues(&m);
            for k in 0..3 {
                assert!((e[k] - d[k]).abs() < 1e-9 * d[2], "{e:?} {d:?}");
            }
        }
    }

    #[test]
    fn an_articulated_rigid_body_is_the_rigid_body_and_its_reduction_the_outer_product() {
        let ic = [[0.3, 0.01, 0.02], [0.01, 0.2, -0.03], [0.02, -0.03, 0.1]];
        let body = Inertia::new(2.0, [0.1, -0.2, 0.3], &ic);
        let rigid = Articulated::rigid(&body);
        let m = Motion { w: [0.3, -1.2, 0.7], v: [-0.4, 0.9, 2.0] };
        let (a, b) = (rigid.apply(&m), body.apply(&m));
        for k in 0..3 {
            assert!((a.n[k] - b.n[k]).abs() < 1e-15 && (a.f[k] - b.f[k]).abs() < 1e-15, "{a:?} {b:?}");
        }
        // (Iᴬ + o − u·uᵀ/d)·m = Iᴬ·m + o·m − u·(u·m)/d, for any m.
        let u = Force { n: [0.2, -0.1, 0.4], f: [1.0, 0.3, -0.5] };
        let mut sum = rigid;
        sum.add_reduced(&rigid, &u, 0.7);
        let (x, y) = (sum.apply(&m), b.add(&b).add(&u.scaled(-u.dot(&m) / 0.7)));
        for k in 0..3 {
            assert!((x.n[k] - y.n[k]).abs() < 1e-14 && (x.f[k] - y.f[k]).abs() < 1e-14, "{x:?} {y:?}");
        }
    }

    #[test]
    fn expressed_out_matches_the_parallel_axis_theorem() {
        // A body rotated and moved: its inertia about the outer origin from the definition.
        let ic = [[0.3, 0.01, 0.02], [0.01, 0.2, -0.03], [0.02, -0.03, 0.1]];
        let (m, c) = (2.0, [0.1, -0.2, 0.3]);
        let pose = Pose { rot: rpy_rotation([0.3, -0.7, 1.1]), pos: [0.5, 0.4, -0.6] };
        let moved = Inertia::new(m, c, &ic).expressed_out(&pose);
        let expected = Inertia::new(m, pose.point(c), &rotate_tensor(&pose.rot, &ic));
        assert!((moved.mass - expected.mass).abs() < 1e-15);
        for k in 0..3 {
            assert!((moved.h[k] - expected.h[k]).abs() < 1e-14);
            for j in 0..3 {
                assert!((moved.io[k][j] - expected.io[k][j]).abs() < 1e-14, "{moved:?} {expected:?}");
            }
        }
    }
}
