//! The positioning tool's dynamics and the paper's task against independent references: the
//! spec's bodies written again here, energies by finite differences, a pendulum, RK4.

use std::f64::consts::{FRAC_PI_2, PI};

use proptest::prelude::*;
use trajscale::robot::torque_coefficients;
use trajscale::{forward_dynamics, inverse_dynamics, ArmCom, Error, Path, TaskMap};
use trajscale::{Dynamics, PaperTask, PositioningTool};

// ---------------------------------------------------------------------------------------------
// Independent reference: the spec's four bodies (plus payload) from positions alone.

/// One rigid body in the plane: mass [kg], inertia [kg·m²], CoM [m], angle [rad].
struct Body {
    m: f64,
    j: f64,
    p: [f64; 2],
    angle: f64,
}

/// The spec's gas-spring axis length `|B − A|` [m] at `q`.
fn spring_len(q: [f64; 2]) -> f64 {
    let (a, b) = spring_ends(q);
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
}

fn spring_ends(q: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let pivot = [0.0, 0.40 + q[0]];
    let a = [pivot[0], pivot[1] - 0.25];
    let b = [pivot[0] + 0.15 * q[1].cos(), pivot[1] + 0.15 * q[1].sin()];
    (a, b)
}

/// Bodies of the spec at `q` (the spring's two bodies only if `spring`).
fn bodies(q: [f64; 2], payload: f64, spring: bool) -> Vec<Body> {
    let pivot = [0.0, 0.40 + q[0]];
    let along = |l: f64| [pivot[0] + l * q[1].cos(), pivot[1] + l * q[1].sin()];
    let mut out = vec![
        Body { m: 8.0, j: 0.0, p: [0.0, q[0] + 0.20], angle: 0.0 },
        Body { m: 4.0, j: 0.12, p: along(0.30), angle: q[1] },
        Body { m: payload, j: 0.0, p: along(0.55), angle: 0.0 },
    ];
    if spring {
        let (a, b) = spring_ends(q);
        let len = spring_len(q);
        let u = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        let phi = u[1].atan2(u[0]);
        out.push(Body { m: 0.30, j: 0.0008, p: [a[0] + 0.08 * u[0], a[1] + 0.08 * u[1]], angle: phi });
        out.push(Body { m: 0.10, j: 0.0002, p: [b[0] - 0.06 * u[0], b[1] - 0.06 * u[1]], angle: phi });
    }
    out
}

/// Kinetic energy [J] with every body's velocity by central differences along `dq`.
fn kinetic(q: [f64; 2], dq: [f64; 2], payload: f64, spring: bool) -> f64 {
    let eps = 1e-6;
    let plus = bodies([q[0] + eps * dq[0], q[1] + eps * dq[1]], payload, spring);
    let minus = bodies([q[0] - eps * dq[0], q[1] - eps * dq[1]], payload, spring);
    plus.iter()
        .zip(&minus)
        .map(|(p, m)| {
            let v = [(p.p[0] - m.p[0]) / (2.0 * eps), (p.p[1] - m.p[1]) / (2.0 * eps)];
            let w = (p.angle - m.angle) / (2.0 * eps);
            0.5 * (p.m * (v[0] * v[0] + v[1] * v[1]) + p.j * w * w)
        })
        .sum()
}

/// Potential energy [J]: gravity on every body plus the spring's `−(F0·L + k·(L0·L − L²/2))`.
fn potential(q: [f64; 2], payload: f64, spring: bool) -> f64 {
    let gravity: f64 = bodies(q, payload, spring).iter().map(|b| b.m * 9.81 * b.p[1]).sum();
    if !spring {
        return gravity;
    }
    let l = spring_len(q);
    gravity - (80.0 * l + 150.0 * (0.30 * l - 0.5 * l * l))
}

/// `M(q)` recovered from the kinetic energy by polarization, row-major.
fn mass_from_energy(q: [f64; 2], payload: f64, spring: bool) -> [f64; 4] {
    let k = |dq: [f64; 2]| kinetic(q, dq, payload, spring);
    let m11 = 2.0 * k([1.0, 0.0]);
    let m22 = 2.0 * k([0.0, 1.0]);
    let m12 = k([1.0, 1.0]) - k([1.0, 0.0]) - k([0.0, 1.0]);
    [m11, m12, m12, m22]
}

fn model_mass(model: &impl Dynamics, q: [f64; 2]) -> [f64; 4] {
    let mut m = [0.0; 4];
    model.mass_matrix(&q, &mut m);
    m
}

fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(a.abs()) + abs
}

fn state() -> impl Strategy<Value = ([f64; 2], [f64; 2], f64)> {
    ((-0.05..0.55f64, -PI..PI), (-1.0..1.0f64, -4.0..4.0f64), 0.0..3.0f64)
        .prop_map(|(q, dq, p)| ([q.0, q.1], [dq.0, dq.1], p))
}

// ---------------------------------------------------------------------------------------------
// Mass matrix, Coriolis, gravity, friction.

proptest! {
    /// `M(q)` equals the polarized kinetic energy of the bodies, to 1e-6 relative per entry.
    #[test]
    fn mass_matrix_matches_kinetic_energy((q, _dq, payload) in state(), spring in any::<bool>()) {
        let model = PositioningTool::nominal().with_payload(payload).unwrap().with_spring(spring);
        let m = model_mass(&model, q);
        let reference = mass_from_energy(q, payload, spring);
        for i in 0..4 {
            prop_assert!(close(m[i], reference[i], 1e-6, 1e-9), "entry {i}: {} vs {}", m[i], reference[i]);
        }
    }

    /// `Ṁ − 2C` is skew-symmetric (Ṁ by central differences along q̇), to 1e-7 of `|Ṁ|` plus
    /// 1e-10 for rounding, and `C·q̇` is the bias without its velocity-linear and static parts.
    #[test]
    fn mdot_minus_2c_is_skew((q, dq, payload) in state()) {
        let model = PositioningTool::plant().with_payload(payload).unwrap();
        let eps = 1e-5;
        let mp = model_mass(&model, [q[0] + eps * dq[0], q[1] + eps * dq[1]]);
        let mm = model_mass(&model, [q[0] - eps * dq[0], q[1] - eps * dq[1]]);
        let mdot: Vec<f64> = (0..4).map(|i| (mp[i] - mm[i]) / (2.0 * eps)).collect();
        let mut c = [0.0; 4];
        model.coriolis_matrix(&q, &dq, &mut c);
        let n: Vec<f64> = (0..4).map(|i| mdot[i] - 2.0 * c[i]).collect();
        let tol = 1e-7 * mdot.iter().fold(0.0f64, |a, v| a.max(v.abs())) + 1e-10;
        prop_assert!(n[0].abs() < tol && n[3].abs() < tol, "{n:?}");
        prop_assert!((n[1] + n[2]).abs() < tol, "{n:?}");

        let (mut h, mut lin, mut g) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        model.bias(&q, &dq, &mut h);
        model.velocity_linear(&q, &dq, &mut lin);
        model.gravity(&q, &mut g);
        for i in 0..2 {
            let cdq = c[2 * i] * dq[0] + c[2 * i + 1] * dq[1];
            prop_assert!(close(h[i] - lin[i] - g[i], cdq, 1e-12, 1e-12));
        }
    }

    /// The velocity-quadratic bias equals Lagrange's `Ṁ·q̇ − ½·∂(q̇ᵀMq̇)/∂q` with `M` from the
    /// test's own kinetic energy and `∂M/∂q_k` by central differences (step 1e-3): to 1e-5 of
    /// `1e-3 + |q̇|²` (the nested differences' noise is about 5e-7·|q̇|²).
    #[test]
    fn coriolis_matches_lagrange((q, dq, payload) in state()) {
        let model = PositioningTool::nominal().with_payload(payload).unwrap();
        let eps = 1e-3;
        let dm = |k: usize| {
            let (mut qp, mut qm) = (q, q);
            qp[k] += eps;
            qm[k] -= eps;
            let (mp, mm) = (mass_from_energy(qp, payload, true), mass_from_energy(qm, payload, true));
            [0, 1, 2, 3].map(|i| (mp[i] - mm[i]) / (2.0 * eps))
        };
        let (d1, d2) = (dm(0), dm(1));
        let mdot = [0, 1, 2, 3].map(|i| d1[i] * dq[0] + d2[i] * dq[1]);
        let quad = |m: [f64; 4]| m[0] * dq[0] * dq[0] + (m[1] + m[2]) * dq[0] * dq[1] + m[3] * dq[1] * dq[1];
        let expected = [
            mdot[0] * dq[0] + mdot[1] * dq[1] - 0.5 * quad(d1),
            mdot[2] * dq[0] + mdot[3] * dq[1] - 0.5 * quad(d2),
        ];
        let (mut h, mut lin, mut g) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        model.bias(&q, &dq, &mut h);
        model.velocity_linear(&q, &dq, &mut lin);
        model.gravity(&q, &mut g);
        let scale = 1e-3 + dq[0] * dq[0] + dq[1] * dq[1];
        for i in 0..2 {
            let got = h[i] - lin[i] - g[i];
            prop_assert!((got - expected[i]).abs() < 1e-5 * scale, "{i}: {got} vs {}", expected[i]);
        }
    }

    /// `gravity(q)` (gravity and static spring force) is `∂V/∂q` of the test's potential, to 1e-7
    /// relative (central differences).
    #[test]
    fn gravity_is_potential_gradient((q, _dq, payload) in state(), spring in any::<bool>()) {
        let model = PositioningTool::nominal().with_payload(payload).unwrap().with_spring(spring);
        let mut g = [0.0; 2];
        model.gravity(&q, &mut g);
        let eps = 1e-5;
        let v = |a: f64, b: f64| potential([q[0] + a, q[1] + b], payload, spring);
        let grad = [(v(eps, 0.0) - v(-eps, 0.0)) / (2.0 * eps), (v(0.0, eps) - v(0.0, -eps)) / (2.0 * eps)];
        for i in 0..2 {
            prop_assert!(close(g[i], grad[i], 1e-7, 1e-7), "{i}: {} vs {}", g[i], grad[i]);
        }
    }

    /// The velocity-linear part is `[b1·q̇1, (b2 + c_gs·L'²)·q̇2]` with `L'` by central differences,
    /// to 1e-8; the trait's default (odd part of the bias) agrees to 1e-10.
    #[test]
    fn velocity_linear_is_friction_and_damping((q, dq, payload) in state()) {
        let model = PositioningTool::nominal().with_payload(payload).unwrap().with_friction([0.7, 1.5]).unwrap();
        let eps = 1e-6;
        let dl = (spring_len([q[0], q[1] + eps]) - spring_len([q[0], q[1] - eps])) / (2.0 * eps);
        let expected = [0.7 * dq[0], (1.5 + 4.0 * dl * dl) * dq[1]];
        let mut lin = [0.0; 2];
        model.velocity_linear(&q, &dq, &mut lin);
        let mut lin_default = [0.0; 2];
        DefaultSplit(model).velocity_linear(&q, &dq, &mut lin_default);
        for i in 0..2 {
            prop_assert!((lin[i] - expected[i]).abs() < 1e-8, "{i}: {} vs {}", lin[i], expected[i]);
            prop_assert!((lin[i] - lin_default[i]).abs() < 1e-10);
        }
    }

    /// Forward and inverse dynamics invert each other (1e-9 relative), and the forward solve
    /// matches Cramer's rule for the 2×2 system.
    #[test]
    fn forward_inverts_inverse((q, dq, payload) in state(), ddq in (-20.0..20.0f64, -20.0..20.0f64)) {
        let model = PositioningTool::plant().with_payload(payload).unwrap();
        let ddq = [ddq.0, ddq.1];
        let (mut tau, mut back) = ([0.0; 2], [0.0; 2]);
        inverse_dynamics(&model, &q, &dq, &ddq, &mut tau).unwrap();
        forward_dynamics(&model, &q, &dq, &tau, &mut back).unwrap();
        for i in 0..2 {
            prop_assert!(close(back[i], ddq[i], 1e-9, 1e-9), "{i}: {} vs {}", back[i], ddq[i]);
        }
        let m = model_mass(&model, q);
        let mut h = [0.0; 2];
        model.bias(&q, &dq, &mut h);
        let r = [tau[0] - h[0], tau[1] - h[1]];
        let det = m[0] * m[3] - m[1] * m[2];
        let cramer = [(r[0] * m[3] - m[1] * r[1]) / det, (m[0] * r[1] - m[2] * r[0]) / det];
        for i in 0..2 {
            prop_assert!(close(back[i], cramer[i], 1e-10, 1e-10));
        }
    }

    /// `τ(c) = c²·τ_a + c·τ_v + τ_0` reproduces the inverse dynamics at `(θ, c·θ', c²·θ'')`.
    #[test]
    fn torque_split_reproduces_scaled_inverse_dynamics((q, dq, payload) in state(), c in 0.0..2.0f64) {
        let model = PositioningTool::plant().with_payload(payload).unwrap();
        let ddq = [0.8, -2.5];
        let (mut ta, mut tv, mut t0) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        torque_coefficients(&model, &q, &dq, &ddq, &mut ta, &mut tv, &mut t0).unwrap();
        let mut tau = [0.0; 2];
        inverse_dynamics(&model, &q, &[c * dq[0], c * dq[1]], &[c * c * ddq[0], c * c * ddq[1]], &mut tau).unwrap();
        for i in 0..2 {
            prop_assert!(close(c * c * ta[i] + c * tv[i] + t0[i], tau[i], 1e-12, 1e-10));
        }
    }
}

/// A model that keeps the trait's default `velocity_linear`.
struct DefaultSplit(PositioningTool);

impl Dynamics for DefaultSplit {
    fn dof(&self) -> usize {
        2
    }
    fn mass_matrix(&self, q: &[f64], out: &mut [f64]) {
        self.0.mass_matrix(q, out)
    }
    fn bias(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        self.0.bias(q, dq, out)
    }
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        self.0.gravity(q, out)
    }
}

#[test]
fn checked_calls_reject_bad_input() {
    let model = PositioningTool::nominal();
    let mut out = [0.0; 2];
    let err = inverse_dynamics(&model, &[0.0], &[0.0; 2], &[0.0; 2], &mut out).unwrap_err();
    assert!(matches!(err, Error::SizeMismatch { field: "q", expected: 2, got: 1 }));
    let err = forward_dynamics(&model, &[0.0; 2], &[f64::NAN, 0.0], &[0.0; 2], &mut out).unwrap_err();
    assert!(matches!(err, Error::NonFinite { field: "dq", index: 0 }));
    assert_eq!(PositioningTool::nominal().with_payload(-1.0).unwrap_err().field(), "payload");
    assert_eq!(PositioningTool::nominal().with_friction([0.0, f64::NAN]).unwrap_err().field(), "friction");
    assert_eq!(PositioningTool::nominal().with_torque_limits([0.0, 1.0]).unwrap_err().field(), "torque_limits");
    assert_eq!(PositioningTool::nominal().torque_limits(), [250.0, 12.0]);
    assert_eq!(PositioningTool::plant().friction(), [0.0, 1.5]);
    assert_eq!(PositioningTool::nominal().working_range(), [[-0.05, 0.55], [-FRAC_PI_2, FRAC_PI_2]]);
}

// ---------------------------------------------------------------------------------------------
// Simulations: energy and pendulum.

type State = [f64; 4];

fn rk4(f: &impl Fn(&State) -> State, x: &State, dt: f64) -> State {
    let add = |a: &State, b: &State, k: f64| std::array::from_fn(|i| a[i] + k * b[i]);
    let k1 = f(x);
    let k2 = f(&add(x, &k1, dt / 2.0));
    let k3 = f(&add(x, &k2, dt / 2.0));
    let k4 = f(&add(x, &k3, dt));
    std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Free motion with `c_gs = 0`, no friction and a payload, for 10 s (RK4, 0.5 ms): the test's
/// total energy drifts by less than 1e-6 of the initial kinetic energy. The input is the
/// constant force `τ1 = m_total·g` (conservative, potential `−τ1·q1`) so that the column
/// floats instead of free-falling; `τ2 = 0`.
#[test]
fn energy_is_conserved_without_damping() {
    let payload = 0.7;
    let model = PositioningTool::nominal().with_spring_damping(0.0).unwrap().with_payload(payload).unwrap();
    let tau = [(8.0 + 4.0 + 0.3 + 0.1 + payload) * 9.81, 0.0];
    let f = |x: &State| {
        let mut ddq = [0.0; 2];
        forward_dynamics(&model, &x[..2], &x[2..], &tau, &mut ddq).unwrap();
        [x[2], x[3], ddq[0], ddq[1]]
    };
    let energy = |x: &State| {
        kinetic([x[0], x[1]], [x[2], x[3]], payload, true) + potential([x[0], x[1]], payload, true) - tau[0] * x[0]
    };
    let mut x = [0.2, 0.3, 0.1, 3.0];
    let (e0, k0) = (energy(&x), kinetic([x[0], x[1]], [x[2], x[3]], payload, true));
    let mut worst = 0.0f64;
    let mut q2_span = (x[1], x[1]);
    for _ in 0..20_000 {
        x = rk4(&f, &x, 5e-4);
        worst = worst.max((energy(&x) - e0).abs());
        q2_span = (q2_span.0.min(x[1]), q2_span.1.max(x[1]));
    }
    assert!(worst < 1e-6 * k0, "drift {worst} J of {k0} J");
    assert!(q2_span.1 - q2_span.0 > 1.0, "the arm must actually swing: {q2_span:?}");
}

/// Slider held, gas spring (force and bodies) removed, with a payload: the hanging equilibrium is
/// `q2 = −π/2` and the small-oscillation period is `2π·sqrt(I_P/(m·g·l))` with
/// `I_P = J2 + m2·l2² + m_p·l_p²`, `m·l = m2·l2 + m_p·l_p`, to 1e-3.
#[test]
fn pendulum_period_matches_small_oscillation_formula() {
    let payload = 0.5;
    let model = PositioningTool::nominal().with_spring(false).with_payload(payload).unwrap();
    let q1 = 0.1;
    let mut g = [0.0; 2];
    model.gravity(&[q1, -FRAC_PI_2], &mut g);
    assert!(g[1].abs() < 1e-12, "hanging is an equilibrium: {}", g[1]);
    let (mut below, mut above) = ([0.0; 2], [0.0; 2]);
    model.gravity(&[q1, -FRAC_PI_2 - 0.01], &mut below);
    model.gravity(&[q1, -FRAC_PI_2 + 0.01], &mut above);
    assert!(below[1] < 0.0 && above[1] > 0.0, "and stable");

    let i_p = 0.12 + 4.0 * 0.30 * 0.30 + payload * 0.55 * 0.55;
    let ml = 4.0 * 0.30 + payload * 0.55;
    let expected = 2.0 * PI * (i_p / (ml * 9.81)).sqrt();

    let f = |x: &State| {
        let (mut m, mut h) = ([0.0; 4], [0.0; 2]);
        model.mass_matrix(&[q1, x[1]], &mut m);
        model.bias(&[q1, x[1]], &[0.0, x[3]], &mut h);
        [0.0, x[3], 0.0, -h[1] / m[3]]
    };
    let dt = 1e-4;
    let mut x = [q1, -FRAC_PI_2 + 1e-3, 0.0, 0.0];
    let mut crossings = Vec::new();
    let mut t = 0.0;
    while crossings.len() < 6 {
        let next = rk4(&f, &x, dt);
        let (a, b) = (x[1] + FRAC_PI_2, next[1] + FRAC_PI_2);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t + dt * a / (a - b));
        }
        x = next;
        t += dt;
    }
    let period = (crossings[5] - crossings[0]) / 5.0;
    assert!(close(period, expected, 1e-3, 0.0), "{period} s vs {expected} s");
}

// ---------------------------------------------------------------------------------------------
// Kinematics and the paper's task.

#[test]
fn com_and_task_map_and_jacobian() {
    let q = [0.13, 0.7];
    let p = PositioningTool::com(q);
    let reference = &bodies(q, 0.0, true)[1].p;
    assert!((p[0] - reference[0]).abs() < 1e-15 && (p[1] - reference[1]).abs() < 1e-15);
    let mut out = [0.0; 2];
    ArmCom.point(&q, &mut out);
    assert_eq!(out, p);
    assert_eq!((ArmCom.dof(), ArmCom.dim()), (2, 2));
    let jac = PositioningTool::com_jacobian(q);
    let eps = 1e-6;
    for j in 0..2 {
        let mut qp = q;
        let mut qm = q;
        qp[j] += eps;
        qm[j] -= eps;
        let (pp, pm) = (PositioningTool::com(qp), PositioningTool::com(qm));
        for i in 0..2 {
            assert!((jac[i][j] - (pp[i] - pm[i]) / (2.0 * eps)).abs() < 1e-9);
        }
    }
}

/// The task's start points: the spec's `(0.25778, 0.67222)`, `q ≈ (0.118763, 0.536951)`; the
/// path starts at the circle's bottom, is at the top halfway and ends at rest where it began.
#[test]
fn paper_task_geometry() {
    let task = PaperTask::paper();
    let start = task.start_com();
    assert!((start[0] - 0.25778).abs() < 5e-6 && (start[1] - 0.67222).abs() < 5e-6, "{start:?}");
    let q0 = task.start_joint_positions().unwrap();
    assert!((q0[0] - 0.118763).abs() < 5e-7 && (q0[1] - 0.536951).abs() < 5e-7, "{q0:?}");
    let first = task.com_reference(0.0);
    assert!((first.p[0] - 0.18).abs() < 1e-15 && (first.p[1] - 0.67).abs() < 1e-15);
    assert_eq!((first.dp, first.ddp), ([0.0; 2], [0.0; 2]));
    let half = task.com_reference(1.0);
    assert!((half.p[0] - 0.18).abs() < 1e-12 && (half.p[1] - 0.83).abs() < 1e-12);
    let end = task.com_reference(5.0);
    assert!((end.p[0] - 0.18).abs() < 1e-12 && (end.p[1] - 0.67).abs() < 1e-12);
    assert!(end.dp.iter().chain(&end.ddp).all(|v| v.abs() < 1e-12));
}

/// Along the task: the IK's `q` puts the CoM on the circle point (1e-12), `q̇` and `q̈` agree with
/// central differences of the IK (1e-6 of their scale), and the CoM reference's own derivatives
/// agree with central differences of its position.
#[test]
fn circle_ik_is_consistent() {
    let task = PaperTask::paper();
    let h = 1e-5;
    for k in 1..40 {
        let s = 2.0 * k as f64 / 40.0;
        let c = task.com_reference(s);
        let j = task.joint_reference(s).unwrap();
        let p = PositioningTool::com(j.q);
        assert!((p[0] - c.p[0]).abs() < 1e-12 && (p[1] - c.p[1]).abs() < 1e-12, "s = {s}");
        let (cp, cm) = (task.com_reference(s + h), task.com_reference(s - h));
        let (jp, jm) = (task.joint_reference(s + h).unwrap(), task.joint_reference(s - h).unwrap());
        for i in 0..2 {
            assert!((c.dp[i] - (cp.p[i] - cm.p[i]) / (2.0 * h)).abs() < 1e-6, "dp s = {s}");
            assert!((c.ddp[i] - (cp.dp[i] - cm.dp[i]) / (2.0 * h)).abs() < 1e-6, "ddp s = {s}");
            assert!((j.dq[i] - (jp.q[i] - jm.q[i]) / (2.0 * h)).abs() < 1e-6, "dq s = {s}");
            assert!((j.ddq[i] - (jp.dq[i] - jm.dq[i]) / (2.0 * h)).abs() < 1e-5, "ddq s = {s}");
        }
    }
    assert!(PositioningTool::com_ik([0.31, 0.7], [0.0; 2], [0.0; 2]).is_err());
}

/// The sampled joint path (201 samples) reproduces the IK between samples to 1e-9.
#[test]
fn sampled_joint_path_follows_ik() {
    let task = PaperTask::paper();
    let path = task.joint_path(201).unwrap();
    assert!((path.duration() - 2.0).abs() < 1e-15);
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for k in 0..200 {
        let s = (k as f64 + 0.37) * 0.01;
        path.eval(s, &mut q, &mut dq, &mut ddq);
        let j = task.joint_reference(s).unwrap();
        for i in 0..2 {
            assert!((q[i] - j.q[i]).abs() < 1e-9, "q s = {s}");
            assert!((dq[i] - j.dq[i]).abs() < 1e-7, "dq s = {s}");
            assert!((ddq[i] - j.ddq[i]).abs() < 1e-4, "ddq s = {s}");
        }
    }
    assert!(matches!(task.sample_joint_path(1), Err(Error::TooFewPoints { .. })));
}
