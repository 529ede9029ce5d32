//! The algorithms on a [`Multibody`] in body-local frames (Featherstone, *Rigid Body Dynamics
//! Algorithms*, 2008): RNEA (inverse dynamics), CRBA (mass matrix), forward dynamics by a
//! Cholesky solve of both, and point kinematics with its Jacobian. Unchecked, allocation-free.

use super::spatial::{add, cross, mul, scale, sub, Force, Inertia, Motion, Pose, Vec3};
use super::{Body, FrameId, JointKind, Multibody, GRAVITY};
use crate::robot::{cholesky_solve, MAX_DOF};

impl Body {
    /// The body frame in its parent's at joint position `q` [rad or m].
    pub(super) fn pose(&self, q: f64) -> Pose {
        let p = &self.placement;
        match self.kind {
            JointKind::Revolute => Pose { rot: rotate_about(&p.rot, self.axis, q), pos: p.pos },
            JointKind::Prismatic => Pose { rot: p.rot, pos: add(p.pos, mul(&p.rot, scale(q, self.axis))) },
        }
    }

    /// The joint's motion for a unit joint velocity (Featherstone's `S`).
    fn subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion { w: self.axis, v: [0.0; 3] },
            JointKind::Prismatic => Motion { w: [0.0; 3], v: self.axis },
        }
    }
}

/// `r·Rot(axis, angle)`, without forming the rotation: `Rot·x = c·x + s·(a × x) + (1 − c)(a·x)·a`
/// applied to the rows of `r` from the right (`(r·Rot)ᵢ = Rotᵀ·rᵢ`).
fn rotate_about(r: &[[f64; 3]; 3], a: Vec3, angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    let mut out = [[0.0; 3]; 3];
    for (o, row) in out.iter_mut().zip(r) {
        let along = (1.0 - c) * (row[0] * a[0] + row[1] * a[1] + row[2] * a[2]);
        let ax = cross(*row, a);
        *o = [
            c * row[0] + s * ax[0] + along * a[0],
            c * row[1] + s * ax[1] + along * a[1],
            c * row[2] + s * ax[2] + along * a[2],
        ];
    }
    out
}

impl Multibody {
    /// Each body's frame in its parent's at joint positions `q`.
    fn poses(&self, q: &[f64], out: &mut [Pose; MAX_DOF]) {
        for ((o, body), qk) in out.iter_mut().zip(&self.bodies).zip(q) {
            *o = body.pose(*qk);
        }
    }

    /// Recursive Newton–Euler: `τ = M·q̈ + C·q̇ + g` into `tau`.
    pub(super) fn rnea(&self, q: &[f64], dq: &[f64], ddq: &[f64], tau: &mut [f64]) {
        let mut poses = [Pose::IDENTITY; MAX_DOF];
        self.poses(q, &mut poses);
        self.rnea_at(&poses, dq, ddq, tau);
    }

    fn rnea_at(&self, poses: &[Pose; MAX_DOF], dq: &[f64], ddq: &[f64], tau: &mut [f64]) {
        // Slot 0 is the world, accelerating upwards so that every body feels gravity.
        let mut v = [Motion::ZERO; MAX_DOF + 1];
        let mut a = [Motion::ZERO; MAX_DOF + 1];
        let mut f = [Force::ZERO; MAX_DOF + 1];
        a[0].v = [0.0, 0.0, GRAVITY];
        for (k, body) in self.bodies.iter().enumerate() {
            let s = body.subspace();
            let vj = s.scaled(dq[k]);
            let vk = poses[k].motion_in(&v[body.parent]).add(&vj);
            let ak = poses[k].motion_in(&a[body.parent]).add(&s.scaled(ddq[k])).add(&vk.cross_motion(&vj));
            let inertia = &body.inertia;
            f[k + 1] = inertia.apply(&ak).add(&vk.cross_force(&inertia.apply(&vk)));
            v[k + 1] = vk;
            a[k + 1] = ak;
        }
        for (k, body) in self.bodies.iter().enumerate().rev() {
            tau[k] = f[k + 1].dot(&body.subspace());
            if body.parent > 0 {
                f[body.parent] = f[body.parent].add(&poses[k].force_out(&f[k + 1]));
            }
        }
    }

    /// Composite rigid-body algorithm: the mass matrix `M(q)` row-major into `out` (`len = dof²`).
    pub(super) fn crba(&self, q: &[f64], out: &mut [f64]) {
        let mut poses = [Pose::IDENTITY; MAX_DOF];
        self.poses(q, &mut poses);
        self.crba_at(&poses, out);
    }

    fn crba_at(&self, poses: &[Pose; MAX_DOF], out: &mut [f64]) {
        let n = self.bodies.len();
        out.fill(0.0);
        let mut composite = [Inertia::ZERO; MAX_DOF];
        for (c, body) in composite.iter_mut().zip(&self.bodies) {
            *c = body.inertia;
        }
        // Children come after their parents: walking backwards, each composite is complete.
        for (i, body) in self.bodies.iter().enumerate().rev() {
            if body.parent > 0 {
                let moved = composite[i].expressed_out(&poses[i]);
                composite[body.parent - 1] = composite[body.parent - 1].add(&moved);
            }
            let s = body.subspace();
            let mut force = composite[i].apply(&s);
            out[i * n + i] = force.dot(&s);
            let mut j = i;
            while self.bodies[j].parent > 0 {
                force = poses[j].force_out(&force);
                j = self.bodies[j].parent - 1;
                let m = force.dot(&self.bodies[j].subspace());
                out[i * n + j] = m;
                out[j * n + i] = m;
            }
        }
    }

    /// `M(q)` and the bias `h(q, q̇)` sharing one pass of joint transforms.
    pub(super) fn crba_and_bias(&self, q: &[f64], dq: &[f64], mass: &mut [f64], bias: &mut [f64]) {
        let mut poses = [Pose::IDENTITY; MAX_DOF];
        self.poses(q, &mut poses);
        self.rnea_at(&poses, dq, &[0.0; MAX_DOF][..self.bodies.len()], bias);
        self.crba_at(&poses, mass);
    }

    /// Forward dynamics `q̈ = M⁻¹(τ − h)` by Cholesky; false if `M` is not positive definite.
    pub(super) fn accelerations(&self, q: &[f64], dq: &[f64], tau: &[f64], ddq: &mut [f64]) -> bool {
        let n = self.bodies.len();
        let mut mass = [0.0; MAX_DOF * MAX_DOF];
        self.crba_and_bias(q, dq, &mut mass[..n * n], ddq);
        for (a, t) in ddq.iter_mut().zip(tau) {
            *a = t - *a;
        }
        cholesky_solve(&mut mass[..n * n], ddq)
    }

    /// World position of the point at `offset` in `frame` into `out`, and its linear Jacobian
    /// (3 × dof row-major) into `jacobian` when given.
    pub(super) fn point_kinematics(
        &self,
        q: &[f64],
        frame: FrameId,
        offset: Vec3,
        out: &mut [f64; 3],
        jacobian: Option<&mut [f64]>,
    ) {
        let f = &self.frames[frame.0];
        // World placements of the bodies up to the frame's (parents have lower slots).
        let mut world = [Pose::IDENTITY; MAX_DOF + 1];
        for (k, body) in self.bodies.iter().enumerate().take(f.slot) {
            world[k + 1] = world[body.parent].compose(&body.pose(q[k]));
        }
        let p = world[f.slot].point(f.placement.point(offset));
        *out = p;
        let Some(jac) = jacobian else { return };
        let n = self.bodies.len();
        jac.fill(0.0);
        let mut slot = f.slot;
        while slot > 0 {
            let body = &self.bodies[slot - 1];
            let axis = mul(&world[slot].rot, body.axis);
            let column = match body.kind {
                JointKind::Revolute => cross(axis, sub(p, world[slot].pos)),
                JointKind::Prismatic => axis,
            };
            for (r, c) in column.iter().enumerate() {
                jac[r * n + slot - 1] = *c;
            }
            slot = body.parent;
        }
    }
}
