//! The algorithms on a [`Multibody`] in body-local frames (Featherstone, *Rigid Body Dynamics
//! Algorithms*, 2008): RNEA (inverse dynamics), CRBA (mass matrix), both sharing one pass of
//! joint transforms, forward dynamics by the articulated-body algorithm (ABA, O(n), as
//! Pinocchio's `aba`; a Cholesky solve of CRBA and RNEA with mimic joints), and point kinematics
//! with its Jacobian. Unchecked; they work in a [`Workspace`] and allocate nothing.
//!
//! A mimic joint's body moves with `multiplier·q[coord] + offset`: its velocity and acceleration
//! scale by the multiplier, and so does its share of the generalized force (`M = Gᵀ·M_bodies·G`).

use super::spatial::{add, cross, mul, scale, tmul, Articulated, Force, Inertia, Motion, Pose, Vec3};
use super::{Body, FrameId, JointKind, Multibody, GRAVITY};
use crate::robot::cholesky_solve;

/// The buffers of the algorithms for one model, sized when it is built (Pinocchio's `Data`).
#[derive(Debug)]
pub(super) struct Workspace {
    /// Each body's frame in its parent's at the current `q`.
    poses: Vec<Pose>,
    /// Velocity, acceleration and force of each slot (slot 0 the world, `k + 1` body `k`).
    v: Vec<Motion>,
    a: Vec<Motion>,
    f: Vec<Force>,
    /// Composite inertia of each body's subtree.
    composite: Vec<Inertia>,
    /// Mass matrix for forward dynamics with mimic joints (`dof²`).
    mass: Vec<f64>,
    /// ABA: each body's articulated inertia, velocity-product acceleration `c`, `U = Iᴬ·S`, and
    /// the joint's `D = Sᵀ·U + shift` and `u = τ − Sᵀ·pᴬ`.
    articulated: Vec<Articulated>,
    c: Vec<Motion>,
    u_force: Vec<Force>,
    d: Vec<f64>,
    u: Vec<f64>,
}

impl Workspace {
    /// Buffers for `bodies` moving joints and `dof` coordinates.
    pub(super) fn new(bodies: usize, dof: usize) -> Self {
        Self {
            poses: vec![Pose::IDENTITY; bodies],
            v: vec![Motion::ZERO; bodies + 1],
            a: vec![Motion::ZERO; bodies + 1],
            f: vec![Force::ZERO; bodies + 1],
            composite: vec![Inertia::ZERO; bodies],
            mass: vec![0.0; dof * dof],
            articulated: vec![Articulated::rigid(&Inertia::ZERO); bodies],
            c: vec![Motion::ZERO; bodies],
            u_force: vec![Force::ZERO; bodies],
            d: vec![0.0; bodies],
            u: vec![0.0; bodies],
        }
    }
}

impl Body {
    /// The joint position [rad or m] at coordinates `q`.
    pub(super) fn position(&self, q: &[f64]) -> f64 {
        self.multiplier * q[self.coord] + self.offset
    }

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
    /// Each body's frame in its parent's at coordinates `q`, into the workspace.
    pub(super) fn poses(&self, ws: &mut Workspace, q: &[f64]) {
        for (o, body) in ws.poses.iter_mut().zip(&self.bodies) {
            *o = body.pose(body.position(q));
        }
    }

    /// Recursive Newton–Euler: `τ = M·q̈ + C·q̇ + g` into `tau`; `None` velocities or
    /// accelerations are zero (the bias, gravity).
    pub(super) fn rnea(&self, ws: &mut Workspace, q: &[f64], dq: Option<&[f64]>, ddq: Option<&[f64]>, tau: &mut [f64]) {
        self.poses(ws, q);
        self.rnea_at(ws, dq, ddq, tau);
    }

    /// RNEA at the workspace's poses.
    fn rnea_at(&self, ws: &mut Workspace, dq: Option<&[f64]>, ddq: Option<&[f64]>, tau: &mut [f64]) {
        let Workspace { poses, v, a, f, .. } = ws;
        // Slot 0 is the world, accelerating upwards so that every body feels gravity.
        v[0] = Motion::ZERO;
        a[0] = Motion { w: [0.0; 3], v: [0.0, 0.0, GRAVITY] };
        for (k, body) in self.bodies.iter().enumerate() {
            let rate = |x: Option<&[f64]>| x.map_or(0.0, |x| body.multiplier * x[body.coord]);
            let s = body.subspace();
            let vj = s.scaled(rate(dq));
            let vk = poses[k].motion_in(&v[body.parent]).add(&vj);
            let ak = poses[k].motion_in(&a[body.parent]).add(&s.scaled(rate(ddq))).add(&vk.cross_motion(&vj));
            let inertia = &body.inertia;
            f[k + 1] = inertia.apply(&ak).add(&vk.cross_force(&inertia.apply(&vk)));
            v[k + 1] = vk;
            a[k + 1] = ak;
        }
        tau.fill(0.0);
        for (k, body) in self.bodies.iter().enumerate().rev() {
            tau[body.coord] += body.multiplier * f[k + 1].dot(&body.subspace());
            if body.parent > 0 {
                f[body.parent] = f[body.parent].add(&poses[k].force_out(&f[k + 1]));
            }
        }
    }

    /// Composite rigid-body algorithm at the workspace's poses: `M(q)` row-major into `out`
    /// (`len = dof²`).
    pub(super) fn crba_at(&self, ws: &mut Workspace, out: &mut [f64]) {
        if self.mimic {
            self.crba_in::<true>(ws, out);
        } else {
            self.crba_in::<false>(ws, out);
        }
    }

    /// CRBA; without `MIMIC` each body is its own coordinate with multiplier 1, so every entry
    /// is written once (the faster loop, as fast as before mimic joints).
    fn crba_in<const MIMIC: bool>(&self, ws: &mut Workspace, out: &mut [f64]) {
        let Workspace { poses, composite, .. } = ws;
        let n = self.joint_names.len();
        out.fill(0.0);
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
            let ci = body.coord;
            if MIMIC {
                out[ci * n + ci] += body.multiplier * body.multiplier * force.dot(&s);
            } else {
                out[ci * n + ci] = force.dot(&s);
            }
            let mut j = i;
            while self.bodies[j].parent > 0 {
                force = poses[j].force_out(&force);
                j = self.bodies[j].parent - 1;
                let other = &self.bodies[j];
                let m = force.dot(&other.subspace());
                let cj = other.coord;
                if MIMIC {
                    // `M = Gᵀ·M_bodies·G`: two bodies of one coordinate add to one entry twice.
                    let m = body.multiplier * other.multiplier * m;
                    out[ci * n + cj] += m;
                    out[cj * n + ci] += m;
                } else {
                    out[ci * n + cj] = m;
                    out[cj * n + ci] = m;
                }
            }
        }
    }

    /// `M(q)` and the bias `h(q, q̇)` sharing one pass of joint transforms.
    pub(super) fn crba_and_bias(&self, ws: &mut Workspace, q: &[f64], dq: &[f64], mass: &mut [f64], bias: &mut [f64]) {
        self.poses(ws, q);
        self.rnea_at(ws, Some(dq), None, bias);
        self.crba_at(ws, mass);
    }

    /// Forward dynamics: `q̈` solving `(M(q) + diag(shift))·q̈ = τ − h(q, q̇)` into `ddq`
    /// (`shift` [kg·m² or kg] a rotor inertia or an implicit step's `h·γ·D`, ≥ 0; `None`: 0); false if the
    /// matrix is not positive definite. ABA without mimic joints, else CRBA, RNEA and Cholesky.
    pub(super) fn accelerations(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        dq: &[f64],
        tau: &[f64],
        shift: Option<&[f64]>,
        ddq: &mut [f64],
    ) -> bool {
        if !self.mimic {
            return self.aba(ws, q, dq, tau, shift, ddq);
        }
        // The mass buffer leaves the workspace for the call (a move, no allocation).
        let mut mass = std::mem::take(&mut ws.mass);
        self.crba_and_bias(ws, q, dq, &mut mass, ddq);
        let n = ddq.len();
        for (i, (a, t)) in ddq.iter_mut().zip(tau).enumerate() {
            *a = t - *a;
            mass[i * n + i] += shift.map_or(0.0, |s| s[i]);
        }
        let ok = cholesky_solve(&mut mass, ddq);
        ws.mass = mass;
        ok
    }

    /// The articulated-body algorithm (Featherstone, Table 7.1), each body its own coordinate:
    /// velocities and bias forces outwards, articulated inertias inwards, accelerations outwards.
    fn aba(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        dq: &[f64],
        tau: &[f64],
        shift: Option<&[f64]>,
        ddq: &mut [f64],
    ) -> bool {
        self.poses(ws, q);
        let Workspace { poses, v, a, f, articulated, c, u_force, d, u, .. } = ws;
        v[0] = Motion::ZERO;
        for (k, body) in self.bodies.iter().enumerate() {
            let vj = body.subspace().scaled(dq[k]);
            let vk = poses[k].motion_in(&v[body.parent]).add(&vj);
            c[k] = vk.cross_motion(&vj);
            f[k + 1] = vk.cross_force(&body.inertia.apply(&vk));
            articulated[k] = Articulated::rigid(&body.inertia);
            v[k + 1] = vk;
        }
        for (k, body) in self.bodies.iter().enumerate().rev() {
            let s = body.subspace();
            let uk = articulated[k].apply(&s);
            d[k] = uk.dot(&s) + shift.map_or(0.0, |s| s[k]);
            u[k] = tau[k] - f[k + 1].dot(&s);
            if !(d[k] > 0.0) {
                return false;
            }
            u_force[k] = uk;
            if body.parent > 0 {
                let reduced = articulated[k].minus_outer(&uk, d[k]);
                let bias = f[k + 1].add(&reduced.apply(&c[k])).add(&uk.scaled(u[k] / d[k]));
                let p = body.parent - 1;
                articulated[p] = articulated[p].add(&reduced.expressed_out(&poses[k]));
                f[body.parent] = f[body.parent].add(&poses[k].force_out(&bias));
            }
        }
        // Slot 0 is the world, accelerating upwards so that every body feels gravity.
        a[0] = Motion { w: [0.0; 3], v: [0.0, 0.0, GRAVITY] };
        for (k, body) in self.bodies.iter().enumerate() {
            let ak = poses[k].motion_in(&a[body.parent]).add(&c[k]);
            ddq[k] = (u[k] - u_force[k].dot(&ak)) / d[k];
            a[k + 1] = ak.add(&body.subspace().scaled(ddq[k]));
        }
        true
    }

    /// World position of the point at `offset` in `frame` into `out`, and its linear Jacobian
    /// (3 × dof row-major, world-aligned) into `jacobian` when given. One walk from the frame's
    /// body up to the world, composing `X = X_{k←frame body}`: each joint's column is written in
    /// the frame body's axes, and all are turned into the world's at the end.
    pub(super) fn point_kinematics(
        &self,
        q: &[f64],
        frame: FrameId,
        offset: Vec3,
        out: &mut [f64; 3],
        mut jacobian: Option<&mut [f64]>,
    ) {
        let f = &self.frames[frame.0];
        let local = f.placement.point(offset);
        let n = self.joint_names.len();
        if let Some(jac) = jacobian.as_deref_mut() {
            jac.fill(0.0);
        }
        let mut x = Pose::IDENTITY;
        let mut slot = f.slot;
        while slot > 0 {
            let body = &self.bodies[slot - 1];
            if let Some(jac) = jacobian.as_deref_mut() {
                // In body coordinates the joint axis passes through the origin.
                let column = match body.kind {
                    JointKind::Revolute => cross(body.axis, x.point(local)),
                    JointKind::Prismatic => body.axis,
                };
                let column = tmul(&x.rot, column);
                for (r, c) in column.iter().enumerate() {
                    jac[r * n + body.coord] += body.multiplier * c;
                }
            }
            x = body.pose(body.position(q)).compose(&x);
            slot = body.parent;
        }
        *out = x.point(local);
        if let Some(jac) = jacobian {
            for c in 0..n {
                let world = mul(&x.rot, [jac[c], jac[n + c], jac[2 * n + c]]);
                for (r, w) in world.iter().enumerate() {
                    jac[r * n + c] = *w;
                }
            }
        }
    }
}
