//! The algorithms on a [`Multibody`] (Featherstone, *Rigid Body Dynamics Algorithms*, 2008):
//! RNEA (inverse dynamics) and CRBA (mass matrix) in body-local frames, sharing one pass of joint
//! transforms; forward dynamics by the articulated-body algorithm in world coordinates (ABA, O(n),
//! as Pinocchio's `aba` with `Convention::WORLD`; a Cholesky solve of CRBA and RNEA with mimic
//! joints); point kinematics with its Jacobian. Every joint turns about (or slides along) its body
//! frame's z (`urdf.rs` turns the frames so), so `S` is a unit vector: a joint's motion is one
//! entry, its share of a force one component, its rotation two columns. Unchecked; they work in a
//! [`Workspace`] and allocate nothing.
//!
//! A mimic joint's body moves with `multiplier·q[coord] + offset`: its velocity and acceleration
//! scale by the multiplier, and so does its share of the generalized force (`M = Gᵀ·M_bodies·G`).

use super::spatial::{cross, mul, tmul, Articulated, Force, Inertia, Mat3, Motion, Pose, Vec3};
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
    /// ABA's quantities of each body.
    aba: Vec<AbaBody>,
}

/// ABA's quantities of one body, in world coordinates.
#[derive(Debug, Clone, Copy)]
struct AbaBody {
    /// The body frame in the world's.
    world: Pose,
    /// The joint's `S`, and the velocity-product acceleration `c = v × S·q̇`.
    s: Motion,
    c: Motion,
    /// The articulated inertia `Iᴬ`, `U = Iᴬ·S`, `D = Sᵀ·U + shift` and `u = τ − Sᵀ·pᴬ`.
    inertia: Articulated,
    big_u: Force,
    d: f64,
    u: f64,
}

impl Workspace {
    /// Buffers for `bodies` moving joints and `dof` coordinates.
    pub(super) fn new(bodies: usize, dof: usize) -> Self {
        let aba = AbaBody {
            world: Pose::IDENTITY,
            s: Motion::ZERO,
            c: Motion::ZERO,
            inertia: Articulated::rigid(&Inertia::ZERO),
            big_u: Force::ZERO,
            d: 0.0,
            u: 0.0,
        };
        Self {
            poses: vec![Pose::IDENTITY; bodies],
            v: vec![Motion::ZERO; bodies + 1],
            a: vec![Motion::ZERO; bodies + 1],
            f: vec![Force::ZERO; bodies + 1],
            composite: vec![Inertia::ZERO; bodies],
            mass: vec![0.0; dof * dof],
            aba: vec![aba; bodies],
        }
    }
}

impl Body {
    /// The joint position [rad or m] at coordinates `q`.
    pub(super) fn position(&self, q: &[f64]) -> f64 {
        self.multiplier * q[self.coord] + self.offset
    }

    /// The body frame in its parent's at joint position `q` [rad or m]: the placement, then the
    /// joint's turn about (or shift along) the body frame's z, its axis.
    #[inline]
    pub(super) fn pose(&self, q: f64) -> Pose {
        let p = &self.placement;
        match self.kind {
            JointKind::Revolute => Pose { rot: turn_z(&p.rot, q), pos: p.pos },
            JointKind::Prismatic => Pose {
                rot: p.rot,
                pos: [p.pos[0] + q * p.rot[0][2], p.pos[1] + q * p.rot[1][2], p.pos[2] + q * p.rot[2][2]],
            },
        }
    }

    /// The joint's motion for a unit joint velocity (Featherstone's `S`), for the algorithms that
    /// take it as a vector (CRBA).
    fn subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion { w: self.axis, v: [0.0; 3] },
            JointKind::Prismatic => Motion { w: [0.0; 3], v: self.axis },
        }
    }

    /// `m + S·x`: the joint's motion at rate `x` added (one entry: `S` is a unit `z`).
    fn plus_joint(&self, mut m: Motion, x: f64) -> Motion {
        match self.kind {
            JointKind::Revolute => m.w[2] += x,
            JointKind::Prismatic => m.v[2] += x,
        }
        m
    }

    /// `v × (S·x)`, the velocity-product acceleration of a body moving at `v` whose joint moves
    /// at rate `x` (`w × x·z = x·(w_y, −w_x, 0)`).
    fn velocity_product(&self, v: &Motion, x: f64) -> Motion {
        let across = |u: Vec3| [x * u[1], -x * u[0], 0.0];
        match self.kind {
            JointKind::Revolute => Motion { w: across(v.w), v: across(v.v) },
            JointKind::Prismatic => Motion { w: [0.0; 3], v: across(v.w) },
        }
    }

    /// `Sᵀ·f`, the joint's share of a force.
    fn joint_share(&self, f: &Force) -> f64 {
        match self.kind {
            JointKind::Revolute => f.n[2],
            JointKind::Prismatic => f.f[2],
        }
    }

    /// The joint's `S` in world coordinates, the body frame at `x` in the world: a turn about
    /// (or a shift along) the frame's z through its origin.
    fn world_subspace(&self, x: &Pose) -> Motion {
        let z = [x.rot[0][2], x.rot[1][2], x.rot[2][2]];
        match self.kind {
            JointKind::Revolute => Motion { w: z, v: cross(x.pos, z) },
            JointKind::Prismatic => Motion { w: [0.0; 3], v: z },
        }
    }
}

/// `r·Rz(angle)`: the first two columns of `r` turned about its third.
#[inline]
fn turn_z(r: &Mat3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    r.map(|[x, y, z]| [c * x + s * y, c * y - s * x, z])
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
        let n = self.bodies.len();
        let Workspace { poses, v, a, f, .. } = ws;
        let (poses, v, a, f) = (&poses[..n], &mut v[..=n], &mut a[..=n], &mut f[..=n]);
        // Slot 0 is the world, accelerating upwards so that every body feels gravity.
        v[0] = Motion::ZERO;
        a[0] = Motion { w: [0.0; 3], v: [0.0, 0.0, GRAVITY] };
        for (k, (body, pose)) in self.bodies.iter().zip(poses).enumerate() {
            let rate = |x: Option<&[f64]>| x.map_or(0.0, |x| body.multiplier * x[body.coord]);
            let (rate_v, rate_a) = (rate(dq), rate(ddq));
            let vk = body.plus_joint(pose.motion_in(&v[body.parent]), rate_v);
            let ak = body.plus_joint(pose.motion_in(&a[body.parent]).add(&body.velocity_product(&vk, rate_v)), rate_a);
            let inertia = &body.inertia;
            f[k + 1] = inertia.apply(&ak).add(&vk.cross_force(&inertia.apply(&vk)));
            v[k + 1] = vk;
            a[k + 1] = ak;
        }
        tau.fill(0.0);
        for (k, (body, pose)) in self.bodies.iter().zip(poses).enumerate().rev() {
            tau[body.coord] += body.multiplier * body.joint_share(&f[k + 1]);
            if body.parent > 0 {
                f[body.parent] = f[body.parent].add(&pose.force_out(&f[k + 1]));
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

    /// The articulated-body algorithm (Featherstone, Table 7.1), each body its own coordinate,
    /// in world coordinates (as Pinocchio's `aba` with `Convention::WORLD`): velocities and bias
    /// forces outwards, articulated inertias inwards (a sum: no change of frame per body),
    /// accelerations outwards.
    fn aba(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        dq: &[f64],
        tau: &[f64],
        shift: Option<&[f64]>,
        ddq: &mut [f64],
    ) -> bool {
        let n = self.bodies.len();
        let Workspace { v, a, f, aba, .. } = ws;
        // Sliced to the body count once, so that the loops index without checks.
        let (v, a, f, aba, dq, tau) = (&mut v[..=n], &mut a[..=n], &mut f[..=n], &mut aba[..n], &dq[..n], &tau[..n]);
        v[0] = Motion::ZERO;
        for (k, (body, q)) in self.bodies.iter().zip(q).enumerate() {
            let local = body.pose(*q);
            let x = match body.parent {
                0 => local,
                p => aba[p - 1].world.compose(&local),
            };
            let s = body.world_subspace(&x);
            let vj = s.scaled(dq[k]);
            let vk = v[body.parent].add(&vj);
            let inertia = body.inertia.expressed_out(&x);
            f[k + 1] = vk.cross_force(&inertia.apply(&vk));
            v[k + 1] = vk;
            let ab = &mut aba[k];
            (ab.world, ab.s, ab.c, ab.inertia) = (x, s, vk.cross_motion(&vj), Articulated::rigid(&inertia));
        }
        for (k, body) in self.bodies.iter().enumerate().rev() {
            let (parents, rest) = aba.split_at_mut(k);
            let ab = &mut rest[0];
            ab.big_u = ab.inertia.apply(&ab.s);
            ab.d = ab.big_u.dot(&ab.s) + shift.map_or(0.0, |s| s[k]);
            ab.u = tau[k] - f[k + 1].dot(&ab.s);
            if !(ab.d > 0.0) {
                return false;
            }
            if body.parent > 0 {
                // The parent takes `Iᵃ = Iᴬ − U·Uᵀ/D` and `pᵃ = p + Iᵃ·c + U·u/D`, with `Iᵃ·c =
                // Iᴬ·c − U·(U·c)/D` (Iᵃ itself never formed).
                let bias =
                    f[k + 1].add(&ab.inertia.apply(&ab.c)).add(&ab.big_u.scaled((ab.u - ab.big_u.dot(&ab.c)) / ab.d));
                parents[body.parent - 1].inertia.add_reduced(&ab.inertia, &ab.big_u, ab.d);
                f[body.parent] = f[body.parent].add(&bias);
            }
        }
        // Slot 0 is the world, accelerating upwards so that every body feels gravity.
        a[0] = Motion { w: [0.0; 3], v: [0.0, 0.0, GRAVITY] };
        for (k, ((body, ab), ddq)) in self.bodies.iter().zip(aba.iter()).zip(ddq.iter_mut()).enumerate() {
            let ak = a[body.parent].add(&ab.c);
            *ddq = (ab.u - ab.big_u.dot(&ak)) / ab.d;
            a[k + 1] = ak.add(&ab.s.scaled(*ddq));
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
