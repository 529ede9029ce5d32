//! The simulated plant's integration: a light link (1e-4 kg·m²) with stiff viscous or Coulomb
//! friction at 1 kHz against an independent fine-step reference of its analytic equation (the
//! default within 1e-6 rad), the one-line diagnosis of a run too stiff for its steps, and a
//! 7-joint arm with a light last link under the controller with friction up to 3 N·m·s/rad.

use trajscale::{
    simulate, ComputedTorque, Controller, Dynamics, ErrorMetric, Faults, FixedTiming, Integrator, JointSpace,
    Multibody, PidConfig, PiecewisePath, Plant, PlantEffects, PlantEffectsConfig, SimConfig, Substeps, Trace,
};

const LINK: &str = include_str!("../../../tests/data/urdf/light_link.urdf");
const LIGHT_WRIST: &str = include_str!("../../../tests/data/urdf/light_wrist.urdf");

/// The light link's constants (tests/data/urdf/light_link.urdf): inertia about the joint
/// [kg·m²] and the gravity torque's amplitude `m·g·l` [N·m].
const INERTIA: f64 = 1e-4;
const GRAVITY_TORQUE: f64 = 0.01 * 9.81 * 0.05;
const HORIZON: f64 = 2.0;

/// No torque at all: the link swings (or creeps) under gravity and friction alone.
struct Zero;

impl Controller for Zero {
    fn dof(&self) -> usize {
        1
    }
    fn reset(&mut self) {}
    fn torque_limits(&self) -> &[f64] {
        &[1.0]
    }
    fn step(
        &mut self,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &[f64],
        _: &[f64],
        _: &[f64],
        tau: &mut [f64],
    ) -> trajscale::Result<bool> {
        tau[0] = 0.0;
        Ok(false)
    }
}

/// `(q, q̇)` of the link's analytic equation `I·q̈ = m·g·l·cos q − b·q̇ − f_c·tanh(q̇/ε)` from rest
/// at `q = 0`, by RK4 at 1 µs (at most 0.1 × any of the cases' relaxation times), sampled every 1 ms.
fn reference(viscous: f64, coulomb: f64, smoothing: f64) -> Vec<f64> {
    let acc = |q: f64, v: f64| (GRAVITY_TORQUE * q.cos() - viscous * v - coulomb * (v / smoothing).tanh()) / INERTIA;
    let (h, per_tick) = (1e-6, 1000);
    let (mut q, mut v) = (0.0f64, 0.0f64);
    let mut out = vec![q];
    for _ in 0..(HORIZON * 1e3).round() as usize {
        for _ in 0..per_tick {
            let (k1q, k1v) = (v, acc(q, v));
            let (k2q, k2v) = (v + 0.5 * h * k1v, acc(q + 0.5 * h * k1q, v + 0.5 * h * k1v));
            let (k3q, k3v) = (v + 0.5 * h * k2v, acc(q + 0.5 * h * k2q, v + 0.5 * h * k2v));
            let (k4q, k4v) = (v + h * k3v, acc(q + h * k3q, v + h * k3v));
            q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        out.push(q);
    }
    out
}

/// The link simulated by trajscale with `integrator` and `substeps` over [`HORIZON`].
fn link(
    viscous: f64,
    coulomb: f64,
    smoothing: f64,
    integrator: Integrator,
    substeps: Substeps,
) -> trajscale::Result<Trace> {
    let effects = PlantEffectsConfig { viscous: vec![viscous], coulomb: vec![coulomb], smoothing, armature: vec![] };
    let plant = Plant::new(PlantEffects::new(Multibody::from_urdf_str(LINK).unwrap(), &effects).unwrap());
    let path = PiecewisePath::quintic(&[0.0], &[0.5], 1.0).unwrap();
    let mut source = FixedTiming::new(path, ErrorMetric::new(JointSpace { dof: 1 }, 1.0).unwrap());
    let cfg = SimConfig { integrator, substeps, ..SimConfig::new(&[1.0], HORIZON) };
    let mut trace = Trace::default();
    simulate(
        &plant,
        &mut Zero,
        &mut source,
        &JointSpace { dof: 1 },
        &[0.0],
        &[0.0],
        &cfg,
        &Faults::default(),
        &mut trace,
        &|| false,
    )?;
    Ok(trace)
}

fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// (viscous [N·m·s/rad], Coulomb [N·m], smoothing [rad/s]): the ranges, the Coulomb
/// friction below the gravity torque (4.9e-3 N·m) so that the link swings and reverses.
const VISCOUS: [(f64, f64, f64); 3] = [(0.1, 0.0, 0.01), (1.0, 0.0, 0.01), (10.0, 0.0, 0.01)];
const COULOMB: [(f64, f64, f64); 4] = [(0.0, 2e-3, 1e-3), (0.0, 2e-3, 1e-2), (0.0, 2e-3, 1e-1), (0.1, 2e-3, 1e-3)];

/// The link with `integrator` and `substeps` against the reference: the largest gap [rad], after
/// checking that the link did move (a frozen plant would pass any comparison).
fn gap(case: (f64, f64, f64), integrator: Integrator, substeps: Substeps) -> f64 {
    let (viscous, coulomb, smoothing) = case;
    let trace = link(viscous, coulomb, smoothing, integrator, substeps).unwrap();
    assert!(trace.q.iter().all(|q| q.is_finite()));
    let reference = reference(viscous, coulomb, smoothing);
    assert!(reference.iter().fold(0.0f64, |m, q| m.max(q.abs())) > 1e-4, "{case:?}: the link hardly moves");
    largest_difference(&trace.q, &reference)
}

#[test]
fn the_default_integration_follows_the_light_link_within_1e_6_rad_at_1_khz() {
    // The criterion at the default settings (`integrator` and `substeps` "auto", which
    // pick Rosenbrock with its error control for a plant with friction).
    let defaults = SimConfig::new(&[1.0], HORIZON);
    for case in VISCOUS.into_iter().chain(COULOMB) {
        let gap = gap(case, defaults.integrator, defaults.substeps);
        assert!(gap < 1e-6, "{case:?}: {gap:.3e} rad off the reference");
    }
}

#[test]
fn a_light_link_with_stiff_viscous_friction_follows_a_fine_step_reference_at_1_khz() {
    for case in VISCOUS {
        let gap = gap(case, Integrator::Rk4, Substeps::Auto);
        assert!(gap < 1e-6, "{case:?}: {gap:.3e} rad off the reference");
    }
}

#[test]
fn a_light_link_with_stiff_coulomb_friction_stays_finite_and_converges_to_the_reference() {
    for case in COULOMB {
        // The default step is stable (finite, near); the reversals through the smoothed Coulomb
        // term's steep band need finer steps for 1e-6 rad (docs/performance.md).
        let coarse = gap(case, Integrator::Rk4, Substeps::Auto);
        assert!(coarse < 1e-3, "{case:?}: {coarse:.3e} rad off the reference");
        let fine = gap(case, Integrator::Rk4, Substeps::Fixed(200));
        assert!(fine < 1e-6, "{case:?}: {fine:.3e} rad off the reference at 200 steps per period");
    }
}

#[test]
fn implicit_damping_keeps_the_light_link_finite_and_near_the_reference_in_one_step() {
    for case in VISCOUS.into_iter().chain(COULOMB) {
        // First order at 1 ms: bounded by h·|q̇|max of the swing, never a blow-up.
        let gap = gap(case, Integrator::ImplicitEuler, Substeps::Auto);
        assert!(gap < 1e-2, "{case:?}: {gap:.3e} rad off the reference");
    }
}

#[test]
fn without_friction_the_default_is_rk4_bit_for_bit() {
    // A rigid plant (the paper's robot, a heavy arm) keeps RK4's traces exactly.
    let default = light_wrist(0.0, Integrator::Auto, Substeps::Auto).unwrap();
    let rk4 = light_wrist(0.0, Integrator::Rk4, Substeps::Fixed(1)).unwrap();
    assert_eq!(default.q, rk4.q);
}

#[test]
fn one_rosenbrock_step_per_period_is_stable_at_any_damping() {
    // h·λ up to 1e4 (f_c / ε = 1000 N·m·s/rad on 1e-4 kg·m², where RK4 would need 5000 steps)
    // at one step per period: L-stable, so finite and near (the error control does the rest).
    for integrator in [Integrator::Ros34pw2, Integrator::Ros2] {
        for case in VISCOUS.into_iter().chain([(0.0, 1.0, 1e-3)]) {
            let trace = link(case.0, case.1, case.2, integrator, Substeps::Fixed(1)).unwrap();
            assert!(trace.q.iter().all(|q| q.is_finite()), "{integrator:?}, {case:?}");
            let gap = largest_difference(&trace.q, &reference(case.0, case.1, case.2));
            assert!(gap < 1e-3, "{integrator:?}, {case:?}: {gap:.3e} rad off the reference");
        }
    }
}

#[test]
fn a_run_too_stiff_for_its_steps_names_time_joint_cause_and_key() {
    let err = link(10.0, 0.0, 0.01, Integrator::Rk4, Substeps::Fixed(1)).unwrap_err();
    let message = err.to_string();
    assert_eq!(err.field(), "sim.substeps", "{message}");
    for part in ["diverged at t = ", "joint 1", "damping / inertia is 100", "sim.substeps", "implicit_euler"] {
        assert!(message.contains(part), "{part:?} missing from: {message}");
    }
}

#[test]
fn a_plant_too_stiff_for_a_thousand_rk4_steps_is_refused_before_it_runs() {
    // f_c / ε = 1000 N·m·s/rad on 1e-4 kg·m²: step × ratio = 10⁴ at 1 ms.
    let err = link(0.0, 1.0, 1e-3, Integrator::Rk4, Substeps::Auto).unwrap_err();
    let message = err.to_string();
    for part in ["sim.substeps", "joint 1", "1.000e4", "implicit_euler"] {
        assert!(message.contains(part), "{part:?} missing from: {message}");
    }
}

/// The light-wrist arm under computed torque on its nominal model along a quintic, the plant
/// with viscous friction `b` on every joint.
fn light_wrist(viscous: f64, integrator: Integrator, substeps: Substeps) -> trajscale::Result<Trace> {
    let model = Multibody::from_urdf_str(LIGHT_WRIST).unwrap();
    let n = model.dof();
    let limits = model.torque_limits().to_vec();
    let effects = PlantEffectsConfig { viscous: vec![viscous; n], ..Default::default() };
    let plant = Plant::new(PlantEffects::new(model.clone(), &effects).unwrap());
    let start = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let goal = [0.5, -0.4, 0.3, -1.9, 0.4, 1.9, -0.6];
    let path = PiecewisePath::quintic(&start, &goal, 1.5).unwrap();
    let mut source = FixedTiming::new(path, ErrorMetric::new(JointSpace { dof: n }, 1.0).unwrap());
    let mut controller = ComputedTorque::new(model, PidConfig::triple_pole(10.0, &limits).unwrap()).unwrap();
    let cfg = SimConfig { integrator, substeps, extra_time: 0.5, ..SimConfig::new(&limits, 2.0) };
    let mut trace = Trace::default();
    let task = JointSpace { dof: n };
    simulate(
        &plant,
        &mut controller,
        &mut source,
        &task,
        &start,
        &[0.0; 7],
        &cfg,
        &Faults::default(),
        &mut trace,
        &|| false,
    )?;
    Ok(trace)
}

#[test]
fn a_light_last_link_with_friction_up_to_3_runs_and_matches_a_finer_step() {
    for viscous in [0.0, 1.0, 3.0] {
        // Today's one RK4 step per period fails from 1 N·m·s/rad on (step × ratio = 7) ...
        let one = light_wrist(viscous, Integrator::Rk4, Substeps::Fixed(1));
        assert_eq!(one.is_err(), viscous > 0.0, "b = {viscous}: {:?}", one.err());
        // ... RK4's automatic steps and the default (Rosenbrock with its error control, RK4
        // without friction) run, within 1e-6 rad of 64 RK4 steps per period.
        let fine = light_wrist(viscous, Integrator::Rk4, Substeps::Fixed(64)).unwrap();
        for integrator in [Integrator::Rk4, Integrator::Auto] {
            let auto = light_wrist(viscous, integrator, Substeps::Auto).unwrap();
            let gap = largest_difference(&auto.q, &fine.q);
            assert!(gap < 1e-6, "b = {viscous}, {integrator:?}: {gap:.3e} rad off the finer step");
            assert!(auto.summary(1e-3).finished);
        }
        // The implicit integrator runs too, at one step per period.
        let implicit = light_wrist(viscous, Integrator::ImplicitEuler, Substeps::Auto).unwrap();
        assert!(implicit.summary(1e-3).finished);
    }
}

#[test]
fn the_rosenbrock_methods_have_their_order_with_the_damping_only_jacobian() {
    // The Jacobian they take is the damping's, not the gravity torque's: a W-method keeps its
    // order for any Jacobian. Halving the step must divide the error by 2^p (p = 2 for ROS2,
    // 3 for ROS34PW2; 0.7 × that for the pre-asymptotic first halving). Smooth, mildly damped
    // (h·λ = 0.1 at one step per period), so that the steps are in the asymptotic range.
    let case = (0.01, 0.0, 0.01);
    for (integrator, order) in [(Integrator::Ros2, 2), (Integrator::Ros34pw2, 3)] {
        let gaps: Vec<f64> = [1, 2, 4].into_iter().map(|k| gap(case, integrator, Substeps::Fixed(k))).collect();
        for pair in gaps.windows(2) {
            let ratio = pair[0] / pair[1];
            let expected = 2f64.powi(order);
            assert!(ratio > 0.7 * expected && ratio < 1.5 * expected, "{integrator:?}: {gaps:?}, ratio {ratio:.2}");
        }
    }
}
