//! The paper's 2-DOF positioning tool with a gas spring (`docs/positioning-tool.md`), analytic.
//!
//! Every body's velocity is `(0, 1)·q̇1 + v(q2)·q̇2` and its angular velocity `w(q2)·q̇2`, so
//! `M11` is the total mass, `M12 = Σ m·v_y`, `M22 = Σ m·|v|² + J·w²`, and all of `M` depends on
//! `q2` only. The Christoffel symbols then leave `C(q, q̇)·q̇ = [M12'·q̇2², ½·M22'·q̇2²]`.

use super::Dynamics;
use crate::error::{check_finite, check_non_negative, Error, Result};
use crate::metric::TaskMap;

/// The spec's parameters, SI units.
pub mod constants {
    use std::f64::consts::FRAC_PI_2;

    /// Gravitational acceleration, along `−y` [m/s²].
    pub const G: f64 = 9.81;
    /// Height of the pivot `P = (0, H + q1)` at `q1 = 0` [m].
    pub const H: f64 = 0.40;
    /// Column (body 1) mass [kg].
    pub const M1: f64 = 8.0;
    /// Column CoM height above `q1` [m].
    pub const D1: f64 = 0.20;
    /// Arm (body 2) mass [kg].
    pub const M2: f64 = 4.0;
    /// Arm CoM distance from the pivot [m].
    pub const L2: f64 = 0.30;
    /// Arm rotational inertia about its CoM [kg·m²].
    pub const J2: f64 = 0.12;
    /// Gas-spring cylinder (body 3) mass [kg].
    pub const M3: f64 = 0.30;
    /// Cylinder CoM distance from `A` along the spring axis [m].
    pub const L3: f64 = 0.08;
    /// Cylinder rotational inertia about its CoM [kg·m²].
    pub const J3: f64 = 0.0008;
    /// Gas-spring piston rod (body 4) mass [kg].
    pub const M4: f64 = 0.10;
    /// Rod CoM distance from `B` back along the spring axis [m].
    pub const L4: f64 = 0.06;
    /// Rod rotational inertia about its CoM [kg·m²].
    pub const J4: f64 = 0.0002;
    /// Depth of the spring's column joint below the pivot: `A = P + (0, −A_DEPTH)` [m].
    pub const A_DEPTH: f64 = 0.25;
    /// Distance of the spring's arm joint from the pivot: `B = P + RB·(cos q2, sin q2)` [m].
    pub const RB: f64 = 0.15;
    /// Spring force at the free length [N].
    pub const F0: f64 = 80.0;
    /// Spring stiffness [N/m].
    pub const K_GS: f64 = 150.0;
    /// Spring reference length [m].
    pub const L0: f64 = 0.30;
    /// Spring damping [N·s/m].
    pub const C_GS: f64 = 4.0;
    /// Plant viscous friction of the prismatic joint [N·s/m].
    pub const B1: f64 = 0.0;
    /// Plant viscous friction of the revolute joint [N·m·s/rad].
    pub const B2: f64 = 1.5;
    /// Payload distance from the pivot along the arm [m].
    pub const L_P: f64 = 0.55;
    /// Actuator limits `[|τ1| (N), |τ2| (N·m)]`.
    pub const TORQUE_LIMITS: [f64; 2] = [250.0, 12.0];
    /// Working range of `q1` [m].
    pub const Q1_RANGE: [f64; 2] = [-0.05, 0.55];
    /// Working range of `q2` [rad].
    pub const Q2_RANGE: [f64; 2] = [-FRAC_PI_2, FRAC_PI_2];
}

use constants::*;

/// Joint positions [m, rad], velocities [m/s, rad/s] and accelerations [m/s², rad/s²].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointState {
    /// `[q1 (m), q2 (rad)]`.
    pub q: [f64; 2],
    /// `[q̇1 (m/s), q̇2 (rad/s)]`.
    pub dq: [f64; 2],
    /// `[q̈1 (m/s²), q̈2 (rad/s²)]`.
    pub ddq: [f64; 2],
}

/// The positioning tool: an immutable model built once (geometry and masses are the spec's
/// constants; payload, friction, gas spring and limits are options).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositioningTool {
    payload: f64,
    friction: [f64; 2],
    spring: bool,
    spring_damping: f64,
    torque_limits: [f64; 2],
}

/// `q2`-dependent terms of the dynamics.
#[derive(Debug, Clone, Copy, Default)]
struct Terms {
    m12: f64,
    m22: f64,
    dm12: f64,
    dm22: f64,
    /// Spring length [m] and its derivative `∂L/∂q2` [m/rad].
    len: f64,
    dlen: f64,
}

impl Terms {
    /// Adds a body of mass `m`, inertia `j`, `v = ∂p/∂q2`, `a = ∂v/∂q2`, `w = ∂φ/∂q2`, `dw = ∂w/∂q2`.
    fn add(&mut self, m: f64, j: f64, v: [f64; 2], a: [f64; 2], w: f64, dw: f64) {
        self.m12 += m * v[1];
        self.m22 += m * (v[0] * v[0] + v[1] * v[1]) + j * w * w;
        self.dm12 += m * a[1];
        self.dm22 += 2.0 * (m * (v[0] * a[0] + v[1] * a[1]) + j * w * dw);
    }
}

impl PositioningTool {
    /// The controller's model: no friction, no payload, gas spring on, spec limits.
    pub fn nominal() -> Self {
        Self { payload: 0.0, friction: [0.0; 2], spring: true, spring_damping: C_GS, torque_limits: TORQUE_LIMITS }
    }

    /// The spec's plant: the nominal model plus viscous friction `[B1, B2]`, no payload.
    pub fn plant() -> Self {
        Self { friction: [B1, B2], ..Self::nominal() }
    }

    /// With a payload point mass `m_p` [kg] (≥ 0) at `L_P` from the pivot along the arm.
    pub fn with_payload(self, m_p: f64) -> Result<Self> {
        check_non_negative("payload", &[m_p])?;
        if m_p > super::MAX_MASS {
            return Err(crate::error::Error::invalid(
                "payload",
                format!("{m_p:e} kg is beyond {:e} kg", super::MAX_MASS),
            ));
        }
        Ok(Self { payload: m_p, ..self })
    }

    /// With viscous joint friction `[b1 (N·s/m), b2 (N·m·s/rad)]` (each ≥ 0).
    pub fn with_friction(self, b: [f64; 2]) -> Result<Self> {
        check_non_negative("friction", &b)?;
        Ok(Self { friction: b, ..self })
    }

    /// With or without the gas spring. Without it, both its force and its two bodies (cylinder
    /// and rod) are removed, leaving column, arm and payload.
    pub fn with_spring(self, spring: bool) -> Self {
        Self { spring, ..self }
    }

    /// With gas-spring damping `c_gs` [N·s/m] (≥ 0; 0 makes the spring conservative).
    pub fn with_spring_damping(self, c_gs: f64) -> Result<Self> {
        check_non_negative("spring_damping", &[c_gs])?;
        Ok(Self { spring_damping: c_gs, ..self })
    }

    /// With actuator limits `[|τ1| (N), |τ2| (N·m)]` (each > 0, `f64::INFINITY` allowed).
    pub fn with_torque_limits(self, torque_limits: [f64; 2]) -> Result<Self> {
        if torque_limits.iter().any(|l| l.is_nan() || *l <= 0.0) {
            return Err(Error::invalid("torque_limits", format!("must be > 0, got {torque_limits:?}")));
        }
        Ok(Self { torque_limits, ..self })
    }

    /// Payload mass [kg].
    pub fn payload(&self) -> f64 {
        self.payload
    }

    /// Viscous friction `[b1 (N·s/m), b2 (N·m·s/rad)]`.
    pub fn friction(&self) -> [f64; 2] {
        self.friction
    }

    /// Whether the gas spring (force and bodies) is present.
    pub fn has_spring(&self) -> bool {
        self.spring
    }

    /// Gas-spring damping `c_gs` [N·s/m].
    pub fn spring_damping(&self) -> f64 {
        self.spring_damping
    }

    /// Actuator limits `[|τ1| (N), |τ2| (N·m)]`.
    pub fn torque_limits(&self) -> [f64; 2] {
        self.torque_limits
    }

    /// Working range `[[q1_min, q1_max] (m), [q2_min, q2_max] (rad)]`.
    pub fn working_range(&self) -> [[f64; 2]; 2] {
        [Q1_RANGE, Q2_RANGE]
    }

    /// Total mass moved by the prismatic joint, `M11` [kg].
    pub fn total_mass(&self) -> f64 {
        let spring = if self.spring { M3 + M4 } else { 0.0 };
        M1 + M2 + self.payload + spring
    }

    /// Arm (body 2) centre of mass `[x, y]` [m] at joint positions `q = [q1 (m), q2 (rad)]`.
    pub fn com(q: [f64; 2]) -> [f64; 2] {
        let (s, c) = q[1].sin_cos();
        [L2 * c, H + q[0] + L2 * s]
    }

    /// Jacobian `∂com/∂q` of [`PositioningTool::com`], `[row x, row y]` of `[∂/∂q1, ∂/∂q2]`
    /// [1, m/rad].
    pub fn com_jacobian(q: [f64; 2]) -> [[f64; 2]; 2] {
        let (s, c) = q[1].sin_cos();
        [[0.0, -L2 * s], [1.0, L2 * c]]
    }

    /// Inverse kinematics of the arm CoM on the `q2 > 0` branch: `q2 = arccos(x/l2)`,
    /// `q1 = y − h − l2·sin q2`, with exact first and second time derivatives, from the point
    /// `p` [m], its velocity `dp` [m/s] and acceleration `ddp` [m/s²]. Fails unless
    /// `0 < q2 < π`, i.e. `|x| < l2`.
    pub fn com_ik(p: [f64; 2], dp: [f64; 2], ddp: [f64; 2]) -> Result<JointState> {
        check_finite("p", &p)?;
        check_finite("dp", &dp)?;
        check_finite("ddp", &ddp)?;
        let ratio = p[0] / L2;
        if ratio.abs() >= 1.0 {
            return Err(Error::invalid("p", format!("x = {} m is out of reach (|x| < {L2} m)", p[0])));
        }
        let q2 = ratio.acos();
        let (s, c) = q2.sin_cos();
        let dq2 = -dp[0] / (L2 * s);
        let ddq2 = -(ddp[0] + L2 * c * dq2 * dq2) / (L2 * s);
        let q1 = p[1] - H - L2 * s;
        let dq1 = dp[1] - L2 * c * dq2;
        let ddq1 = ddp[1] - L2 * (c * ddq2 - s * dq2 * dq2);
        Ok(JointState { q: [q1, q2], dq: [dq1, dq2], ddq: [ddq1, ddq2] })
    }

    /// Gas-spring length `L` [m] and `∂L/∂q2` [m/rad] at arm angle `q2` [rad].
    pub fn spring_length(q2: f64) -> (f64, f64) {
        let g = SpringGeometry::at(q2);
        (g.len, g.dlen)
    }

    /// Writes the Coriolis/centrifugal matrix `C(q, q̇)` from the Christoffel symbols of `M`
    /// (row-major, `len = 4`) [kg·m/s, kg·m²/s per entry]; `Ṁ − 2C` is skew-symmetric.
    pub fn coriolis_matrix(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        let t = self.terms(q[1]);
        out[..4].copy_from_slice(&[0.0, t.dm12 * dq[1], 0.0, 0.5 * t.dm22 * dq[1]]);
    }

    fn terms(&self, q2: f64) -> Terms {
        let (s, c) = q2.sin_cos();
        let mut t = Terms::default();
        t.add(M2, J2, [-L2 * s, L2 * c], [-L2 * c, -L2 * s], 1.0, 0.0);
        t.add(self.payload, 0.0, [-L_P * s, L_P * c], [-L_P * c, -L_P * s], 0.0, 0.0);
        if self.spring {
            let g = SpringGeometry::from_sin_cos(s, c);
            let (u1, u2) = (g.du, g.ddu);
            t.add(M3, J3, scale(L3, u1), scale(L3, u2), g.dphi, g.ddphi);
            let v4 = [g.dd[0] - L4 * u1[0], g.dd[1] - L4 * u1[1]];
            let a4 = [g.ddd[0] - L4 * u2[0], g.ddd[1] - L4 * u2[1]];
            t.add(M4, J4, v4, a4, g.dphi, g.ddphi);
            t.len = g.len;
            t.dlen = g.dlen;
        }
        t
    }

    /// Static generalized forces `[N, N·m]`: gravity and the spring force without damping.
    fn static_forces(&self, t: &Terms) -> [f64; 2] {
        let spring = if self.spring { -t.dlen * (F0 + K_GS * (L0 - t.len)) } else { 0.0 };
        [G * self.total_mass(), G * t.m12 + spring]
    }

    /// Velocity-linear generalized forces `[N, N·m]`: friction and spring damping.
    fn linear_forces(&self, dq: &[f64], t: &Terms) -> [f64; 2] {
        let damping = if self.spring { self.spring_damping * t.dlen * t.dlen } else { 0.0 };
        [self.friction[0] * dq[0], (self.friction[1] + damping) * dq[1]]
    }
}

impl Default for PositioningTool {
    fn default() -> Self {
        Self::nominal()
    }
}

impl Dynamics for PositioningTool {
    fn dof(&self) -> usize {
        2
    }

    fn mass_matrix(&self, q: &[f64], out: &mut [f64]) {
        let t = self.terms(q[1]);
        out[..4].copy_from_slice(&[self.total_mass(), t.m12, t.m12, t.m22]);
    }

    fn bias(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        let t = self.terms(q[1]);
        self.bias_from_terms(dq, &t, out);
    }

    fn mass_and_bias(&self, q: &[f64], dq: &[f64], mass: &mut [f64], bias: &mut [f64]) {
        let t = self.terms(q[1]);
        mass[..4].copy_from_slice(&[self.total_mass(), t.m12, t.m12, t.m22]);
        self.bias_from_terms(dq, &t, bias);
    }

    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        let t = self.terms(q[1]);
        out[..2].copy_from_slice(&self.static_forces(&t));
    }

    fn velocity_linear(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        let t = self.terms(q[1]);
        out[..2].copy_from_slice(&self.linear_forces(dq, &t));
    }
}

impl PositioningTool {
    /// The bias `h(q, q̇)` from precomputed terms at `q`.
    fn bias_from_terms(&self, dq: &[f64], t: &Terms, out: &mut [f64]) {
        let st = self.static_forces(t);
        let lin = self.linear_forces(dq, t);
        let w2 = dq[1] * dq[1];
        out[0] = t.dm12 * w2 + lin[0] + st[0];
        out[1] = 0.5 * t.dm22 * w2 + lin[1] + st[1];
    }
}

/// Gas-spring geometry at `q2`: `D = B − A`, its length `L`, axis `u`, angle `φ`, and their
/// first and second derivatives with respect to `q2`.
struct SpringGeometry {
    dd: [f64; 2],
    ddd: [f64; 2],
    len: f64,
    dlen: f64,
    du: [f64; 2],
    ddu: [f64; 2],
    dphi: f64,
    ddphi: f64,
}

impl SpringGeometry {
    fn at(q2: f64) -> Self {
        let (s, c) = q2.sin_cos();
        Self::from_sin_cos(s, c)
    }

    /// The geometry from `sin q2`, `cos q2`.
    fn from_sin_cos(s: f64, c: f64) -> Self {
        let d = [RB * c, RB * s + A_DEPTH];
        let d1 = [-RB * s, RB * c];
        let d2 = [-RB * c, -RB * s];
        let len = dot(d, d).sqrt();
        let dlen = dot(d, d1) / len;
        let ddlen = (dot(d1, d1) + dot(d, d2) - dlen * dlen) / len;
        let u = scale(1.0 / len, d);
        let du = [(d1[0] - u[0] * dlen) / len, (d1[1] - u[1] * dlen) / len];
        let ddu =
            [(d2[0] - 2.0 * du[0] * dlen - u[0] * ddlen) / len, (d2[1] - 2.0 * du[1] * dlen - u[1] * ddlen) / len];
        let dphi = cross(d, d1) / (len * len);
        let ddphi = cross(d, d2) / (len * len) - 2.0 * dphi * dlen / len;
        Self { dd: d1, ddd: d2, len, dlen, du, ddu, dphi, ddphi }
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn scale(k: f64, v: [f64; 2]) -> [f64; 2] {
    [k * v[0], k * v[1]]
}

/// The arm's centre of mass (body 2) as a [`TaskMap`]: `q = [q1 (m), q2 (rad)]` → `[x, y]` [m],
/// the point the paper measures its tracking error at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ArmCom;

impl TaskMap for ArmCom {
    fn dof(&self) -> usize {
        2
    }
    fn dim(&self) -> usize {
        2
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        out[..2].copy_from_slice(&PositioningTool::com([q[0], q[1]]));
    }
}
