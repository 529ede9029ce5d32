//! The controllers in closed loop with the positioning tool or decoupled masses (RK4 plant, 1 kHz
//! zero-order hold): computed torque against the triple pole's analytic error response, plus
//! saturation and anti-windup; independent-joint PID against the same response on decoupled
//! joints and the plant's gravity when holding; PD with gravity compensation against its
//! equilibrium `K_p·e = g(q) − ĝ(q)`; every law saturating at its configured limits, allocation-free.

use crate::alloc_counter::allocations_in;

use trajscale::{
    forward_dynamics, inverse_dynamics, paper_controller_config, ArmCom, ComputedTorque, Controller, Dynamics, Error,
    IndependentPid, PaperTask, Path, PdConfig, PdGravity, PidConfig, PositioningTool, TaskMap,
};

const DT: f64 = 1e-3;
const SUBSTEPS: usize = 4;

type State = [f64; 4];

/// Advances the plant by one sample `DT` under the held torque `tau` (RK4, `SUBSTEPS` steps).
fn plant_step(plant: &PositioningTool, x: &State, tau: &[f64; 2]) -> State {
    plant_step_for(plant, x, tau, DT)
}

/// Advances the plant by `dt` [s] under the held torque `tau` (RK4, `SUBSTEPS` steps).
fn plant_step_for(plant: &PositioningTool, x: &State, tau: &[f64; 2], dt: f64) -> State {
    let f = |x: &State| {
        let mut ddq = [0.0; 2];
        forward_dynamics(plant, &x[..2], &x[2..], tau, &mut ddq).unwrap();
        [x[2], x[3], ddq[0], ddq[1]]
    };
    let h = dt / SUBSTEPS as f64;
    let mut x = *x;
    for _ in 0..SUBSTEPS {
        let add = |a: &State, b: &State, k: f64| std::array::from_fn(|i| a[i] + k * b[i]);
        let k1 = f(&x);
        let k2 = f(&add(&x, &k1, h / 2.0));
        let k3 = f(&add(&x, &k2, h / 2.0));
        let k4 = f(&add(&x, &k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    x
}

fn paper_controller() -> ComputedTorque<PositioningTool> {
    ComputedTorque::new(PositioningTool::nominal(), paper_controller_config()).unwrap()
}

#[test]
fn paper_gains_from_triple_pole() {
    let c = paper_controller_config();
    assert_eq!((c.kd.clone(), c.kp.clone(), c.ki.clone()), (vec![30.0; 2], vec![300.0; 2], vec![1000.0; 2]));
    assert_eq!(c.torque_limits, vec![250.0, 12.0]);
    assert!(c.conditional_integration);
    let c = PidConfig::triple_pole(4.0, &[1.0]).unwrap();
    assert_eq!((c.kd[0], c.kp[0], c.ki[0]), (12.0, 48.0, 64.0));
}

/// Worst CoM error [m] tracking the whole task (2 s, then 0.5 s holding the end) with the exact
/// model from the path's start at rest, sampled every `dt` [s]; panics if it saturates.
fn worst_tracking_error(dt: f64) -> f64 {
    let path = PaperTask::paper().joint_path(201).unwrap();
    let plant = PositioningTool::nominal();
    let mut ctl = paper_controller();
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    path.eval(0.0, &mut q, &mut dq, &mut ddq);
    let mut x = [q[0], q[1], 0.0, 0.0];
    let (mut worst, mut tau) = (0.0f64, [0.0; 2]);
    let steps = (2.5 / dt).round() as usize;
    for k in 0..steps {
        path.eval(k as f64 * dt, &mut q, &mut dq, &mut ddq);
        let saturated = ctl.step(dt, &x[..2], &x[2..], &q, &dq, &ddq, &mut tau).unwrap();
        assert!(!saturated, "saturated at t = {}", k as f64 * dt);
        let (mut p, mut p_ref) = ([0.0; 2], [0.0; 2]);
        ArmCom.point(&x[..2], &mut p);
        ArmCom.point(&q, &mut p_ref);
        worst = worst.max(trajscale::distance(&p, &p_ref));
        x = plant_step_for(&plant, &x, &tau, dt);
    }
    worst
}

/// Exact model, reference starting at the plant state: at 1 kHz the CoM error stays below
/// 5e-5 m (0.0625 % of R, an eighth of the paper's `e1`) without saturating, and it is the
/// zero-order hold's: halving the sample period halves it (ratio within [1.7, 2.3]).
#[test]
fn exact_model_tracks_the_paper_task() {
    let (at_1khz, at_2khz) = (worst_tracking_error(DT), worst_tracking_error(DT / 2.0));
    assert!(at_1khz < 5e-5, "worst CoM error {at_1khz} m");
    let ratio = at_1khz / at_2khz;
    assert!((1.7..2.3).contains(&ratio), "error {at_1khz} m at 1 kHz, {at_2khz} m at 2 kHz");
}

/// Exact model, constant reference `q0 + e0`, plant at rest at `q0`, no saturation: the error
/// follows the triple pole's `e(t) = e0·(1 + ωt − ω²t²)·e^{−ωt}` to 1.5 % of `e0` (sampling at
/// `ω·Δt = 0.01` plus the rectangular integral cost about 1 %).
#[test]
fn error_follows_triple_pole_response() {
    let (omega, e0) = (10.0, [0.004, 0.003]);
    let plant = PositioningTool::nominal();
    let mut ctl = paper_controller();
    let q0 = [0.2, 0.6];
    let q_ref = [q0[0] + e0[0], q0[1] + e0[1]];
    let mut x = [q0[0], q0[1], 0.0, 0.0];
    let mut tau = [0.0; 2];
    let mut worst = [0.0f64; 2];
    for k in 0..1000 {
        let t = k as f64 * DT;
        for i in 0..2 {
            let expected = e0[i] * (1.0 + omega * t - omega * omega * t * t) * (-omega * t).exp();
            worst[i] = worst[i].max((q_ref[i] - x[i] - expected).abs() / e0[i]);
        }
        assert!(!ctl.step(DT, &x[..2], &x[2..], &q_ref, &[0.0; 2], &[0.0; 2], &mut tau).unwrap());
        x = plant_step(&plant, &x, &tau);
    }
    assert!(worst[0] < 0.015 && worst[1] < 0.015, "relative deviation {worst:?}");
}

/// Small error: the torque is exactly `M̂·v + ĥ` (by inverse dynamics) and not saturated. Large
/// error: each component is clamped to its limit and saturation is reported.
#[test]
fn saturation_clamps_to_limits() {
    let model = PositioningTool::nominal();
    let mut ctl = paper_controller();
    let (q, dq) = ([0.1, 0.5], [0.05, -0.4]);
    let (q_ref, dq_ref, ddq_ref) = ([0.101, 0.502], [0.06, -0.35], [0.3, -0.2]);
    let mut tau = [0.0; 2];
    assert!(!ctl.step(DT, &q, &dq, &q_ref, &dq_ref, &ddq_ref, &mut tau).unwrap());
    let v: Vec<f64> = (0..2)
        .map(|i| {
            let e = q_ref[i] - q[i];
            ddq_ref[i] + 30.0 * (dq_ref[i] - dq[i]) + 300.0 * e + 1000.0 * e * DT
        })
        .collect();
    let mut expected = [0.0; 2];
    inverse_dynamics(&model, &q, &dq, &v, &mut expected).unwrap();
    for i in 0..2 {
        assert!((tau[i] - expected[i]).abs() < 1e-12 * (1.0 + expected[i].abs()), "{tau:?} vs {expected:?}");
    }

    ctl.reset();
    assert!(ctl.step(DT, &q, &dq, &[0.5, 1.5], &[0.0; 2], &[0.0; 2], &mut tau).unwrap());
    assert_eq!(tau, [250.0, 12.0]);
    assert!(ctl.step(DT, &q, &dq, &[-0.5, -1.5], &[0.0; 2], &[0.0; 2], &mut tau).unwrap());
    assert_eq!(tau, [-250.0, -12.0]);
}

/// A held large error for 5 s: without conditional integration the integral stops at its
/// limit (0.02); with it (the default) the saturated samples do not let it grow at all; an
/// unsaturated sample integrates; `reset` clears it.
#[test]
fn anti_windup_bounds_the_integral() {
    let (q, dq, q_ref) = ([0.1, 0.5], [0.0; 2], [0.3, 0.9]);
    let mut tau = [0.0; 2];

    let mut config = paper_controller_config();
    config.conditional_integration = false;
    let mut clamped = ComputedTorque::new(PositioningTool::nominal(), config).unwrap();
    for _ in 0..5000 {
        clamped.step(DT, &q, &dq, &q_ref, &dq, &dq, &mut tau).unwrap();
    }
    assert_eq!(clamped.integral(), &[0.02, 0.02]);

    let mut ctl = paper_controller();
    for _ in 0..5000 {
        assert!(ctl.step(DT, &q, &dq, &q_ref, &dq, &dq, &mut tau).unwrap());
    }
    assert_eq!(ctl.integral(), &[0.0, 0.0]);

    let small = [0.1001, 0.5001];
    assert!(!ctl.step(DT, &q, &dq, &small, &dq, &dq, &mut tau).unwrap());
    assert!((ctl.integral()[0] - 1e-4 * DT).abs() < 1e-15);
    ctl.reset();
    assert_eq!(ctl.integral(), &[0.0, 0.0]);
}

/// The integral cancels what the model lacks: with the plant's friction and a 1 kg payload the
/// error holding a point settles below 1e-6 (1 s after a step of 2 mm / 2 mrad), which a PD law
/// could not do against the payload's weight.
#[test]
fn integral_removes_steady_state_error() {
    let plant = PositioningTool::plant().with_payload(1.0).unwrap();
    let mut ctl = paper_controller();
    let q0 = [0.2, 0.6];
    let mut g = [0.0; 2];
    plant.gravity(&q0, &mut g);
    let mut x = [q0[0], q0[1], 0.0, 0.0];
    let q_ref = [0.202, 0.602];
    let mut tau = [0.0; 2];
    for _ in 0..3000 {
        ctl.step(DT, &x[..2], &x[2..], &q_ref, &[0.0; 2], &[0.0; 2], &mut tau).unwrap();
        x = plant_step(&plant, &x, &tau);
    }
    assert!((x[0] - q_ref[0]).abs() < 1e-6 && (x[1] - q_ref[1]).abs() < 1e-6, "{x:?}");
    assert!((tau[0] - g[0]).abs() < 0.5 && (tau[1] - g[1]).abs() < 0.05, "holds the payload: {tau:?} vs {g:?}");
}

#[test]
fn rejects_bad_input_and_config() {
    let mut ctl = paper_controller();
    let mut tau = [0.0; 2];
    let z = [0.0; 2];
    let err = ctl.step(DT, &[0.0], &z, &z, &z, &z, &mut tau).unwrap_err();
    assert!(matches!(err, Error::SizeMismatch { field: "q", .. }));
    let err = ctl.step(DT, &z, &z, &[f64::NAN, 0.0], &z, &z, &mut tau).unwrap_err();
    assert!(matches!(err, Error::NonFinite { field: "q_ref", index: 0 }));
    assert_eq!(ctl.step(-1.0, &z, &z, &z, &z, &z, &mut tau).unwrap_err().field(), "dt");
    assert_eq!(ctl.step(DT, &z, &z, &z, &z, &z, &mut [0.0; 3]).unwrap_err().field(), "tau");
    let one_joint = PidConfig::triple_pole(10.0, &[1.0]).unwrap();
    assert!(ComputedTorque::new(PositioningTool::nominal(), one_joint).is_err());
    let mut bad = paper_controller_config();
    bad.kp[1] = -1.0;
    assert_eq!(bad.validate().unwrap_err().field(), "kp");
    assert!(PidConfig::triple_pole(0.0, &[1.0]).is_err());
    assert_eq!(ctl.model().dof(), 2);
}

// ---------------------------------------------------------------------------------------------
// Independent-joint PID and PD with gravity compensation.

/// Decoupled point masses `m_i` [kg], no gravity: `τ = diag(m)·q̈` (for the model-based laws).
struct Masses(Vec<f64>);

impl Dynamics for Masses {
    fn dof(&self) -> usize {
        self.0.len()
    }
    fn mass_matrix(&self, _q: &[f64], out: &mut [f64]) {
        let n = self.0.len();
        out.fill(0.0);
        for (i, m) in self.0.iter().enumerate() {
            out[i * n + i] = *m;
        }
    }
    fn bias(&self, _q: &[f64], _dq: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn gravity(&self, _q: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// A constant torque held over `DT` moves a free mass exactly: `q += v·DT + a·DT²/2`, `v += a·DT`.
fn masses_step(masses: &[f64], q: &mut [f64], dq: &mut [f64], tau: &[f64]) {
    for i in 0..masses.len() {
        let a = tau[i] / masses[i];
        q[i] += dq[i] * DT + 0.5 * a * DT * DT;
        dq[i] += a * DT;
    }
}

/// Independent-joint PID with the triple-pole gains times each joint's mass, on free masses:
/// the error follows `e(t) = e0·(1 + ωt − ω²t²)·e^{−ωt}`, the computed-torque law's response, to
/// 1.5 % of `e0` (sampling at `ω·Δt = 0.01` and the rectangular integral).
#[test]
fn independent_pid_on_free_masses_follows_the_triple_pole() {
    let (omega, masses, e0) = (10.0, [2.0, 0.5, 8.0], [0.004, -0.003, 0.002]);
    let config = PidConfig::triple_pole(omega, &[1e3; 3]).unwrap().times_inertia(&masses).unwrap();
    assert_eq!((config.kp[2], config.kd[1], config.ki[0]), (8.0 * 300.0, 0.5 * 30.0, 2.0 * 1000.0));
    let mut ctl = IndependentPid::new(config).unwrap();
    let (mut q, mut dq, mut tau) = ([0.1, -0.2, 0.3], [0.0; 3], [0.0; 3]);
    let q_ref: Vec<f64> = q.iter().zip(&e0).map(|(a, e)| a + e).collect();
    let mut worst = 0.0f64;
    for k in 0..1000 {
        let t = k as f64 * DT;
        for i in 0..3 {
            let expected = e0[i] * (1.0 + omega * t - omega * omega * t * t) * (-omega * t).exp();
            worst = worst.max((q_ref[i] - q[i] - expected).abs() / e0[i].abs());
        }
        assert!(!ctl.step(DT, &q, &dq, &q_ref, &[0.0; 3], &[0.0; 3], &mut tau).unwrap());
        masses_step(&masses, &mut q, &mut dq, &tau);
    }
    assert!(worst < 0.015, "relative deviation {worst}");
}

/// Independent-joint PID holding a point of the positioning tool (coupled, with gravity, a gas
/// spring, friction and a 1 kg payload, none of it known to the law): the integral takes over
/// the static torque, so the error settles below 1e-6 and the torque is the plant's own
/// `g(q_ref)` to 1e-4 relative.
#[test]
fn independent_pid_integral_holds_the_plants_gravity() {
    let plant = PositioningTool::plant().with_payload(1.0).unwrap();
    let inertia = [plant.total_mass(), 0.6];
    let mut config = PidConfig::triple_pole(10.0, &[250.0, 12.0]).unwrap().times_inertia(&inertia).unwrap();
    config.integral_limit = vec![1.0; 2];
    let mut ctl = IndependentPid::new(config).unwrap();
    let q_ref = [0.2, 0.6];
    let mut g = [0.0; 2];
    plant.gravity(&q_ref, &mut g);
    let (mut x, mut tau) = ([0.198, 0.598, 0.0, 0.0], [0.0; 2]);
    for _ in 0..6000 {
        ctl.step(DT, &x[..2], &x[2..], &q_ref, &[0.0; 2], &[0.0; 2], &mut tau).unwrap();
        x = plant_step(&plant, &x, &tau);
    }
    assert!((x[0] - q_ref[0]).abs() < 1e-6 && (x[1] - q_ref[1]).abs() < 1e-6, "{x:?}");
    for i in 0..2 {
        assert!((tau[i] - g[i]).abs() < 1e-4 * g[i].abs(), "joint {i}: {tau:?} vs g = {g:?}");
    }
}

/// PD with gravity compensation holding a point: with the plant's own model the error vanishes
/// (Takegaki & Arimoto); with a payload the model lacks it settles where `K_p·e = g(q) − ĝ(q)`,
/// the equilibrium of the law, checked at the final state to 1e-6 relative.
#[test]
fn pd_gravity_settles_at_its_equilibrium() {
    let config = PdConfig { kp: vec![3000.0, 150.0], kd: vec![600.0, 12.0], torque_limits: vec![250.0, 12.0] };
    let q_ref = [0.2, 0.6];
    for payload in [0.0, 1.0] {
        let plant = PositioningTool::nominal().with_payload(payload).unwrap();
        let mut ctl = PdGravity::new(PositioningTool::nominal(), config.clone()).unwrap();
        let (mut x, mut tau) = ([0.19, 0.58, 0.0, 0.0], [0.0; 2]);
        for _ in 0..8000 {
            ctl.step(DT, &x[..2], &x[2..], &q_ref, &[0.0; 2], &[0.0; 2], &mut tau).unwrap();
            x = plant_step(&plant, &x, &tau);
        }
        let (mut g, mut g_model) = ([0.0; 2], [0.0; 2]);
        plant.gravity(&x[..2], &mut g);
        PositioningTool::nominal().gravity(&x[..2], &mut g_model);
        for i in 0..2 {
            let e = q_ref[i] - x[i];
            let expected = (g[i] - g_model[i]) / config.kp[i];
            assert!(
                (e - expected).abs() < 1e-6 * expected.abs() + 1e-10,
                "payload {payload}, joint {i}: {e} vs {expected}"
            );
        }
        if payload == 0.0 {
            assert!((x[0] - q_ref[0]).abs() < 1e-10 && (x[1] - q_ref[1]).abs() < 1e-10, "{x:?}");
        } else {
            // The payload's weight on the slider alone: 9.81 N over K_p = 3000 N/m.
            assert!((q_ref[0] - x[0] - 9.81 / 3000.0).abs() < 1e-3 * 9.81 / 3000.0, "{x:?}");
        }
    }
}

/// Every law, far from its reference, puts each torque at its configured limit (either sign) and
/// reports it; near it, none.
#[test]
fn every_controller_saturates_at_its_configured_limits() {
    let limits = [7.0, 0.5];
    let ct = ComputedTorque::new(PositioningTool::nominal(), PidConfig::triple_pole(10.0, &limits).unwrap()).unwrap();
    let pid = IndependentPid::new(PidConfig::triple_pole(10.0, &limits).unwrap().times_inertia(&[12.0, 0.5]).unwrap())
        .unwrap();
    let pd = PdGravity::new(
        Masses(vec![1.0, 1.0]),
        PdConfig { kp: vec![100.0; 2], kd: vec![20.0; 2], torque_limits: limits.to_vec() },
    )
    .unwrap();
    let controllers: Vec<Box<dyn Controller>> = vec![Box::new(ct), Box::new(pid), Box::new(pd)];
    for (k, mut ctl) in controllers.into_iter().enumerate() {
        assert_eq!((ctl.dof(), ctl.torque_limits()), (2, &limits[..]));
        let (q, zero, mut tau) = ([0.1, 0.5], [0.0; 2], [0.0; 2]);
        assert!(ctl.step(DT, &q, &zero, &[0.6, 1.5], &zero, &zero, &mut tau).unwrap(), "law {k}");
        assert_eq!(tau, limits, "law {k}");
        assert!(ctl.step(DT, &q, &zero, &[-0.4, -0.5], &zero, &zero, &mut tau).unwrap(), "law {k}");
        assert_eq!(tau, [-7.0, -0.5], "law {k}");
        ctl.reset();
    }
    // Near the reference the PD law on massless-gravity joints gives exactly K_p·e + K_d·ė.
    let mut pd =
        PdGravity::new(Masses(vec![1.0]), PdConfig { kp: vec![100.0], kd: vec![20.0], torque_limits: vec![7.0] })
            .unwrap();
    let mut tau = [0.0];
    assert!(!pd.step(DT, &[0.1], &[0.05], &[0.11], &[0.0], &[3.0], &mut tau).unwrap());
    assert!((tau[0] - (100.0 * 0.01 - 20.0 * 0.05)).abs() < 1e-12, "{tau:?}");
}

#[test]
fn independent_pid_and_pd_gravity_reject_bad_input_naming_the_field() {
    let base = PidConfig::triple_pole(10.0, &[1.0, 2.0]).unwrap();
    assert_eq!(base.clone().times_inertia(&[1.0]).unwrap_err().field(), "inertia");
    assert_eq!(base.clone().times_inertia(&[1.0, 0.0]).unwrap_err().field(), "inertia");
    assert_eq!(base.clone().times_inertia(&[1.0, f64::NAN]).unwrap_err().field(), "inertia");
    let mut bad = base.clone();
    bad.ki = vec![1.0];
    assert!(matches!(IndependentPid::new(bad), Err(Error::SizeMismatch { field: "ki", .. })));
    let mut pid = IndependentPid::new(base).unwrap();
    let (z, mut tau) = ([0.0; 2], [0.0; 2]);
    assert_eq!(pid.step(DT, &z, &z, &z, &z, &[f64::INFINITY, 0.0], &mut tau).unwrap_err().field(), "ddq_ref");
    assert_eq!(pid.step(f64::NAN, &z, &z, &z, &z, &z, &mut tau).unwrap_err().field(), "dt");

    let good = PdConfig { kp: vec![1.0; 2], kd: vec![1.0; 2], torque_limits: vec![1.0; 2] };
    let cases = [
        ("kp", PdConfig { kp: vec![-1.0, 1.0], ..good.clone() }),
        ("kd", PdConfig { kd: vec![1.0, f64::NAN], ..good.clone() }),
        ("kd", PdConfig { kd: vec![1.0], ..good.clone() }),
        ("torque_limits", PdConfig { torque_limits: vec![1.0, 0.0], ..good.clone() }),
        ("torque_limits", PdConfig { kp: vec![], kd: vec![], torque_limits: vec![] }),
        ("config", PdConfig { kp: vec![1.0; 3], kd: vec![1.0; 3], torque_limits: vec![1.0; 3] }),
    ];
    for (field, config) in cases {
        assert_eq!(PdGravity::new(PositioningTool::nominal(), config).unwrap_err().field(), field);
    }
    let mut pd = PdGravity::new(PositioningTool::nominal(), good).unwrap();
    assert_eq!(pd.step(DT, &z, &z, &z, &z, &z, &mut [0.0; 3]).unwrap_err().field(), "tau");
    assert_eq!(pd.step(DT, &[0.0], &z, &z, &z, &z, &mut tau).unwrap_err().field(), "q");
}

#[test]
fn every_controller_step_allocates_nothing() {
    let limits = [250.0, 12.0];
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(
            ComputedTorque::new(PositioningTool::nominal(), PidConfig::triple_pole(10.0, &limits).unwrap()).unwrap(),
        ),
        Box::new(IndependentPid::new(PidConfig::triple_pole(10.0, &limits).unwrap()).unwrap()),
        Box::new(
            PdGravity::new(
                PositioningTool::nominal(),
                PdConfig { kp: vec![1e3; 2], kd: vec![50.0; 2], torque_limits: limits.to_vec() },
            )
            .unwrap(),
        ),
    ];
    let references: Vec<[f64; 2]> = (0..2000).map(|k| [0.2 + 1e-4 * k as f64, 0.5 - 1e-3 * (k % 300) as f64]).collect();
    for ctl in &mut controllers {
        let (q, dq, mut tau) = ([0.2, 0.5], [0.01, -0.02], [0.0; 2]);
        let count = allocations_in(|| {
            for q_ref in &references {
                let _ = ctl.step(DT, &q, &dq, q_ref, &dq, &dq, &mut tau);
            }
            ctl.reset();
        });
        assert_eq!(count, 0);
    }
}
