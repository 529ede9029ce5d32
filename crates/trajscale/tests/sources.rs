//! The reference sources' baselines: Hollerbach's uniform rate against hand-solved single-joint models, a scan over
//! the rate and the positioning tool's torques; the torque-limited on-line source in closed loop
//! (no saturation with exact knowledge, nominal timing with ample limits, slower with low limits,
//! finite through a sensor dropout) and allocation-free per tick; the error-based source's
//! reported error against a brute-force nearest point at checks and the reference between them.

use crate::alloc_counter::allocations_in;

use trajscale::robot::constants::TORQUE_LIMITS;
use trajscale::{
    hollerbach_rate, inverse_dynamics, paper_controller_config, retime_uniform, simulate, ArmCom, ComputedTorque,
    Dynamics, Error, ErrorMetric, ErrorScaling, Faults, FixedTiming, JointSpace, NearestConfig, PaperTask, Path,
    PidConfig, PiecewisePath, Plant, Policy, PositioningTool, Reference, ReferenceSource, ScalerConfig, SimConfig,
    TimeScaler, TorqueLimited, TorqueLimitedConfig, Trace, TrackingScaler,
};

// ---------------------------------------------------------------------------------------------
// Single-joint models solvable by hand.

/// `τ = I·q̈ + b·q̇ + g0 + w·cos q` (a pendulum-like joint: `w = m·g·l`; `w = 0` is a pure
/// inertia under a constant load `g0`).
struct Joint {
    inertia: f64,
    damping: f64,
    g0: f64,
    w: f64,
}

impl Dynamics for Joint {
    fn dof(&self) -> usize {
        1
    }
    fn mass_matrix(&self, _q: &[f64], out: &mut [f64]) {
        out[0] = self.inertia;
    }
    fn bias(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        out[0] = self.damping * dq[0] + self.g0 + self.w * q[0].cos();
    }
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        out[0] = self.g0 + self.w * q[0].cos();
    }
}

fn inertia_load(inertia: f64, g0: f64) -> Joint {
    Joint { inertia, damping: 0.0, g0, w: 0.0 }
}

/// `θ''` at `samples` uniform points of `path` (1 joint).
fn accelerations(path: &impl Path, samples: usize) -> Vec<f64> {
    let (mut q, mut dq, mut ddq) = ([0.0], [0.0], [0.0]);
    (0..samples)
        .map(|k| {
            path.eval(path.duration() * k as f64 / (samples - 1) as f64, &mut q, &mut dq, &mut ddq);
            ddq[0]
        })
        .collect()
}

/// Largest `|τ_i|/L_i` of `model` along `path` (run at its own timing) at `samples` points.
fn max_torque_ratio(model: &impl Dynamics, path: &impl Path, limits: &[f64], samples: usize) -> f64 {
    let n = model.dof();
    let (mut q, mut dq, mut ddq, mut tau) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut worst = 0.0f64;
    for k in 0..samples {
        path.eval(path.duration() * k as f64 / (samples - 1) as f64, &mut q, &mut dq, &mut ddq);
        inverse_dynamics(model, &q, &dq, &ddq, &mut tau).unwrap();
        for (t, l) in tau.iter().zip(limits) {
            worst = worst.max(t.abs() / l);
        }
    }
    worst
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn hollerbach_inertia_under_load_is_solved_by_hand() {
    // τ = I·c²·θ'' + g0 on a rest-to-rest quintic of amplitude Δ over T: θ''_max = (10/√3)·Δ/T²,
    // θ''_min = −θ''_max. For g0 > 0 the upper limit binds on the accelerating side:
    // c² = (L − g0)/(I·θ''_max) (the lower side allows (L + g0)/(I·θ''_max), more).
    let (inertia, limit, delta, duration) = (0.5, 10.0, 1.2, 2.0);
    let path = PiecewisePath::quintic(&[0.3], &[0.3 + delta], duration).unwrap();
    let samples = 2001;
    let peak = accelerations(&path, samples).into_iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let analytic_peak = 10.0 / 3f64.sqrt() * delta / (duration * duration);
    assert!(rel(peak, analytic_peak) < 1e-6, "grid peak {peak} vs {analytic_peak}");
    for g0 in [4.0, -4.0, 0.0] {
        let model = inertia_load(inertia, g0);
        let c = hollerbach_rate(&model, &path, &[limit], samples).unwrap();
        // Either sign of g0: the side where the load adds to the inertial torque binds.
        let by_hand = ((limit - g0.abs()) / (inertia * peak)).sqrt();
        assert!(rel(c, by_hand) < 1e-12, "g0 = {g0}: {c} vs {by_hand}");
        let analytic = ((limit - g0.abs()) / (inertia * analytic_peak)).sqrt();
        assert!(rel(c, analytic) < 1e-6, "g0 = {g0}: {c} vs {analytic}");
    }
    // A path going down (θ'' flips sign) gives the same rate.
    let down = PiecewisePath::quintic(&[0.3], &[0.3 - delta], duration).unwrap();
    let c_up = hollerbach_rate(&inertia_load(inertia, 4.0), &path, &[limit], samples).unwrap();
    let c_down = hollerbach_rate(&inertia_load(inertia, 4.0), &down, &[limit], samples).unwrap();
    assert!(rel(c_up, c_down) < 1e-12);
}

#[test]
fn hollerbach_pendulum_rate_is_the_edge_of_the_feasible_rates() {
    // A damped pendulum: τ = I·c²·θ'' + b·c·θ' + m·g·l·cos θ. The returned rate touches the
    // limit at a sample, every slower rate keeps it at every sample (scan), a hair faster breaks it.
    for (damping, path) in [
        (0.0, PiecewisePath::quintic(&[-0.5], &[1.4], 1.5).unwrap()),
        (2.0, PiecewisePath::quintic(&[-0.5], &[1.4], 1.5).unwrap()),
        (6.0, PiecewisePath::quintic(&[1.4], &[-0.5], 1.5).unwrap()),
    ] {
        let model = Joint { inertia: 0.8, damping, g0: 0.0, w: 4.0 * 9.81 * 0.25 };
        let (limit, samples) = (14.0, 1201);
        let c = hollerbach_rate(&model, &path, &[limit], samples).unwrap();
        let at = |rate: f64| {
            let fast = retime_uniform(&path, rate, 301).unwrap();
            max_torque_ratio(&model, &fast, &[limit], samples)
        };
        assert!((at(c) - 1.0).abs() < 1e-9, "b = {damping}: max ratio {} at c = {c}", at(c));
        assert!(at(c * (1.0 + 1e-6)) > 1.0, "b = {damping}: not maximal");
        for k in 1..=200 {
            let slower = c * k as f64 / 200.0;
            assert!(at(slower) <= 1.0 + 1e-12, "b = {damping}: rate {slower} violates");
        }
    }
}

#[test]
fn hollerbach_positioning_tool_touches_and_keeps_the_limits() {
    let task = PaperTask::paper();
    let path = task.joint_path(401).unwrap();
    let model = PositioningTool::nominal();
    let c = hollerbach_rate(&model, &path, &TORQUE_LIMITS, 4001).unwrap();
    // The path's own timing uses about 58 % of a limit, so the uniform scaling speeds it up.
    assert!(c > 1.0 && c < 2.0, "c = {c}");
    // Ten times finer sampling moves the rate by < 1e-8 relative: the torque between the 4001
    // samples exceeds them by less than that, which bounds the violation checked below.
    let c_fine = hollerbach_rate(&model, &path, &TORQUE_LIMITS, 40_001).unwrap();
    assert!(rel(c_fine, c) < 1e-8, "{c} vs {c_fine}");
    // Retimed through the path's own 401 knots: exactly θ(c·t).
    let fast = retime_uniform(&path, c, 401).unwrap();
    assert!(rel(fast.duration(), task.duration / c) < 1e-14);
    let touch = max_torque_ratio(&model, &fast, &TORQUE_LIMITS, 4001);
    assert!((touch - 1.0).abs() < 1e-6, "max |τ|/L on the rate's samples = {touch}");
    let fine = max_torque_ratio(&model, &fast, &TORQUE_LIMITS, 40_001);
    assert!(fine <= 1.0 + 1e-6, "max |τ|/L on a 10× finer grid = {fine}");
    // The retimed path matches θ(c·t) between the knots too.
    let (mut a, mut da, mut dda, mut b, mut db, mut ddb) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    for k in 0..=997 {
        let t = fast.duration() * k as f64 / 997.0;
        fast.eval(t, &mut a, &mut da, &mut dda);
        path.eval(c * t, &mut b, &mut db, &mut ddb);
        for j in 0..2 {
            assert!((a[j] - b[j]).abs() < 1e-12);
            assert!((da[j] - c * db[j]).abs() < 1e-9);
            assert!((dda[j] - c * c * ddb[j]).abs() < 1e-6);
        }
    }
    println!("hollerbach: c = {c:.9}, travel time {:.6} s", fast.duration());
}

#[test]
fn hollerbach_rejects_bad_input_naming_the_field() {
    let path = PiecewisePath::quintic(&[0.0], &[1.0], 1.0).unwrap();
    let heavy = inertia_load(1.0, 20.0);
    // The static load alone is beyond the limit: infeasible at any speed.
    let err = hollerbach_rate(&heavy, &path, &[10.0], 101).unwrap_err();
    assert_eq!(err.field(), "torque_limits");
    assert!(err.to_string().contains("any speed"), "{err}");
    // At the limit with the torque growing with the rate: no positive rate.
    let err = hollerbach_rate(&inertia_load(1.0, 10.0), &path, &[10.0], 101).unwrap_err();
    assert_eq!(err.field(), "torque_limits");
    // No finite rate reaches an infinite limit.
    let err = hollerbach_rate(&heavy, &path, &[f64::INFINITY], 101).unwrap_err();
    assert_eq!(err.field(), "torque_limits");
    for bad in [0.0, -1.0, f64::NAN] {
        assert_eq!(hollerbach_rate(&heavy, &path, &[bad], 101).unwrap_err().field(), "torque_limits");
    }
    assert!(matches!(
        hollerbach_rate(&heavy, &path, &[1.0, 2.0], 101),
        Err(Error::SizeMismatch { field: "torque_limits", .. })
    ));
    assert!(matches!(hollerbach_rate(&heavy, &path, &[30.0], 1), Err(Error::TooFewPoints { field: "samples", .. })));
    let two = PiecewisePath::quintic(&[0.0, 0.0], &[1.0, 1.0], 1.0).unwrap();
    assert!(matches!(hollerbach_rate(&heavy, &two, &[30.0], 11), Err(Error::SizeMismatch { field: "path", .. })));
    for bad in [0.0, -2.0, f64::NAN, f64::INFINITY] {
        assert_eq!(retime_uniform(&path, bad, 11).unwrap_err().field(), "rate");
    }
    assert!(matches!(retime_uniform(&path, 1.0, 1), Err(Error::TooFewPoints { field: "samples", .. })));
}

// ---------------------------------------------------------------------------------------------
// Torque-limited on-line scaling in closed loop.

/// A closed loop on the positioning tool with the torque-limited source: the plant is `plant`,
/// the controller and the source use the nominal model; source, controller and plant all get
/// the limits `limits`.
fn run_torque_limited(
    task: &PaperTask,
    plant: PositioningTool,
    limits: [f64; 2],
    margin: f64,
    on_path: bool,
    faults: &Faults,
) -> Trace {
    run_torque_limited_with(task, plant, limits, margin, on_path, faults, true)
}

fn run_torque_limited_with(
    task: &PaperTask,
    plant: PositioningTool,
    limits: [f64; 2],
    margin: f64,
    on_path: bool,
    faults: &Faults,
    speed_limit: bool,
) -> Trace {
    let path = task.joint_path(401).unwrap();
    let config = PidConfig::triple_pole(10.0, &limits).unwrap();
    let source_config =
        TorqueLimitedConfig { speed_limit, ..TorqueLimitedConfig::from_controller(&config, margin, 1e-3) };
    let metric = ErrorMetric::new(ArmCom, task.radius).unwrap();
    let mut source = TorqueLimited::new(path, PositioningTool::nominal(), metric, source_config).unwrap();
    let mut controller = ComputedTorque::new(PositioningTool::nominal(), config).unwrap();
    let q0 = if on_path { task.joint_reference(0.0).unwrap().q } else { task.start_joint_positions().unwrap() };
    let cfg = SimConfig::new(&limits, task.duration / 0.05 + 2.0);
    let mut trace = Trace::default();
    simulate(
        &Plant::new(plant),
        &mut controller,
        &mut source,
        &ArmCom,
        &q0,
        &[0.0; 2],
        &cfg,
        faults,
        &mut trace,
        &|| false,
    )
    .unwrap();
    trace
}

/// The same loop with the path at its own timing.
fn run_nominal(task: &PaperTask, limits: [f64; 2]) -> Trace {
    let path = task.joint_path(401).unwrap();
    let config = PidConfig::triple_pole(10.0, &limits).unwrap();
    let mut source = FixedTiming::new(path, ErrorMetric::new(ArmCom, task.radius).unwrap());
    let mut controller = ComputedTorque::new(PositioningTool::nominal(), config).unwrap();
    let q0 = task.joint_reference(0.0).unwrap().q;
    let cfg = SimConfig::new(&limits, task.duration + 2.0);
    let mut trace = Trace::default();
    let plant = Plant::new(PositioningTool::nominal());
    simulate(
        &plant,
        &mut controller,
        &mut source,
        &ArmCom,
        &q0,
        &[0.0; 2],
        &cfg,
        &Faults::default(),
        &mut trace,
        &|| false,
    )
    .unwrap();
    trace
}

#[test]
fn torque_limited_with_exact_knowledge_never_saturates() {
    // The paper's task needs about 58 % of the limits: the source keeps the nominal timing.
    let task = PaperTask::paper();
    let trace = run_torque_limited(&task, PositioningTool::nominal(), TORQUE_LIMITS, 0.05, true, &Faults::default());
    let summary = trace.summary(1e-3);
    assert!(summary.finished && !trace.saturated.iter().any(|s| *s), "{summary:?}");
    assert!((summary.travel_time - task.duration).abs() < 1.5e-3, "{summary:?}");
    // Twice as fast a task exceeds the limits at its own timing; the source slows down where
    // needed and no torque reaches a limit.
    let fast = PaperTask { duration: 1.0, ..task };
    let nominal = run_nominal(&fast, TORQUE_LIMITS);
    assert!(nominal.saturated.iter().any(|s| *s), "the fast task must need more than the limits");
    let trace = run_torque_limited(&fast, PositioningTool::nominal(), TORQUE_LIMITS, 0.05, true, &Faults::default());
    let summary = trace.summary(1e-3);
    assert!(summary.finished, "{summary:?}");
    assert!(
        !trace.saturated.iter().any(|s| *s),
        "saturated {} ticks: {summary:?}",
        trace.saturated.iter().filter(|s| **s).count()
    );
    assert!(summary.travel_time > fast.duration + 0.02, "{summary:?}");
    let hollerbach = fast.duration
        / hollerbach_rate(&PositioningTool::nominal(), &fast.joint_path(401).unwrap(), &TORQUE_LIMITS, 4001).unwrap();
    let worst = trace
        .tau
        .chunks(2)
        .map(|t| (t[0].abs() / TORQUE_LIMITS[0]).max(t[1].abs() / TORQUE_LIMITS[1]))
        .fold(0.0, f64::max);
    println!(
        "fast task (T = 1 s): torque-limited travel time {:.3} s (Hollerbach {hollerbach:.3} s), max |τ|/L {worst:.3}, {summary:?}",
        summary.travel_time
    );
    // Without the speed-limit curve the myopic choice of s̈ is trapped where joint 2's α passes
    // through 0 while it must brake: it saturates (the reason for the curve), but still finishes.
    let myopic = run_torque_limited_with(
        &fast,
        PositioningTool::nominal(),
        TORQUE_LIMITS,
        0.05,
        true,
        &Faults::default(),
        false,
    );
    let myopic_summary = myopic.summary(1e-3);
    assert!(myopic_summary.finished && myopic.saturated.iter().any(|s| *s), "{myopic_summary:?}");
    println!("fast task, myopic (no speed-limit curve): {myopic_summary:?}");
}

#[test]
fn torque_limited_speed_limit_curve_is_one_for_the_paper_task_and_lower_for_a_fast_one() {
    let metric = || ErrorMetric::new(ArmCom, 0.08).unwrap();
    let config = TorqueLimitedConfig::from_controller(&paper_controller_config(), 0.05, 1e-3);
    let task = PaperTask::paper();
    let source =
        TorqueLimited::new(task.joint_path(401).unwrap(), PositioningTool::nominal(), metric(), config.clone())
            .unwrap();
    assert!((0..=200).all(|k| source.speed_limit(task.duration * k as f64 / 200.0) == 1.0));
    let fast = PaperTask { duration: 1.0, ..task };
    let source =
        TorqueLimited::new(fast.joint_path(401).unwrap(), PositioningTool::nominal(), metric(), config.clone())
            .unwrap();
    let curve: Vec<f64> = (0..=1000).map(|k| source.speed_limit(fast.duration * k as f64 / 1000.0)).collect();
    let lowest = curve.iter().cloned().fold(f64::INFINITY, f64::min);
    // Below the path's own timing somewhere, but never below Hollerbach's uniform rate for the
    // curve's limits, (1 − profile_slack)·(1 − margin)·τ_max (running uniformly at that rate is
    // one admissible way, checked here on a superset of the curve's points).
    let allowed = TORQUE_LIMITS.map(|l| 0.95 * 0.95 * l);
    let uniform = hollerbach_rate(&PositioningTool::nominal(), &fast.joint_path(401).unwrap(), &allowed, 4001).unwrap();
    assert!(lowest < 1.0 && lowest >= uniform * (1.0 - 1e-3), "lowest {lowest}, uniform {uniform}");
    assert!(curve.iter().all(|v| *v > 0.0 && *v <= 1.0));
    println!("fast task: speed-limit curve min {lowest:.4}, Hollerbach rate (0.9025 L) {uniform:.4}");
    // A static torque beyond the reduced limits: the path cannot be tracked.
    let low = TorqueLimitedConfig { torque_limits: vec![100.0, 12.0], kp: config.kp.clone(), ..config };
    let err = TorqueLimited::new(task.joint_path(401).unwrap(), PositioningTool::nominal(), metric(), low).unwrap_err();
    assert_eq!(err.field(), "torque_limits");
}

#[test]
fn torque_limited_with_ample_limits_keeps_the_nominal_timing() {
    let task = PaperTask { duration: 1.0, ..PaperTask::paper() };
    let limits = TORQUE_LIMITS.map(|l| 100.0 * l);
    let trace = run_torque_limited(&task, PositioningTool::nominal(), limits, 0.05, true, &Faults::default());
    for (k, (t, s)) in trace.t.iter().zip(&trace.s).enumerate() {
        assert!((s - t.min(task.duration)).abs() < 1e-9, "tick {k}: s = {s} at t = {t}");
    }
    assert!(trace.rate.iter().all(|r| *r == 1.0 || *r == 0.0));
    assert!((trace.summary(1e-3).travel_time - task.duration).abs() < 1.5e-3);
}

#[test]
fn torque_limited_with_low_limits_is_slower_but_finishes() {
    let task = PaperTask::paper();
    let limits = [0.6 * TORQUE_LIMITS[0], 0.6 * TORQUE_LIMITS[1]];
    let plant = PositioningTool::plant(); // friction b2 = 1.5, unknown to the source
    let trace = run_torque_limited(&task, plant, limits, 0.1, false, &Faults::default());
    let summary = trace.summary(1e-3);
    assert!(summary.finished, "{summary:?}");
    assert!(summary.travel_time > task.duration + 0.05, "{summary:?}");
    assert!(summary.travel_time < task.duration / 0.05, "{summary:?}");
    // s never decreases, stays in [0, T_orig], and the rate stays in [min_rate, max_rate].
    assert!(trace.s.windows(2).all(|w| w[1] >= w[0]));
    assert!(trace.s.iter().all(|s| (0.0..=task.duration).contains(s)));
    assert!(trace.rate.iter().all(|r| *r == 0.0 || (0.05..=1.0).contains(r)));
    println!("low limits (0.6×), plant friction, off-path start: {summary:?}");
}

#[test]
fn torque_limited_outputs_stay_finite_through_a_sensor_dropout() {
    let task = PaperTask::paper();
    let faults = Faults { dropout: Some([0.4, 0.7]), ..Faults::default() };
    let trace = run_torque_limited(&task, PositioningTool::plant(), TORQUE_LIMITS, 0.05, false, &faults);
    for column in [&trace.s, &trace.rate, &trace.travel_time, &trace.error, &trace.q_ref, &trace.tau] {
        assert!(column.iter().all(|v| v.is_finite()));
    }
    assert!(trace.summary(1e-3).finished);
    // Direct calls with NaN and infinite measurements and a bad clock.
    let path = task.joint_path(101).unwrap();
    let config = TorqueLimitedConfig::from_controller(&paper_controller_config(), 0.05, 1e-3);
    let metric = ErrorMetric::new(ArmCom, task.radius).unwrap();
    let mut source = TorqueLimited::new(path, PositioningTool::nominal(), metric, config).unwrap();
    let mut out = Reference::new(2);
    let q0 = task.joint_reference(0.0).unwrap().q;
    for (k, (q, t)) in [
        (q0, 0.0),
        ([f64::NAN, 0.2], 0.001),
        ([f64::INFINITY, f64::NAN], 0.002),
        (q0, f64::NAN),
        (q0, 0.001),
        ([1e300, -1e300], 0.003),
    ]
    .into_iter()
    .enumerate()
    {
        let sample = source.step(t, &q, &[0.0; 2], &mut out);
        let values = [sample.s, sample.rate, sample.travel_time];
        assert!(
            values.iter().chain(&out.q).chain(&out.dq).chain(&out.ddq).all(|v| v.is_finite()),
            "call {k}: {sample:?}"
        );
        // The error of an absurd but finite measurement may overflow to +inf; never NaN.
        assert!(!sample.error.is_nan() && sample.error >= 0.0, "call {k}: {sample:?}");
    }
}

#[test]
fn torque_limited_step_allocates_nothing() {
    let task = PaperTask::paper();
    let path = task.joint_path(101).unwrap();
    let config = TorqueLimitedConfig::from_controller(&paper_controller_config(), 0.05, 1e-3);
    let metric = ErrorMetric::new(ArmCom, task.radius).unwrap();
    let mut source = TorqueLimited::new(path, PositioningTool::nominal(), metric, config).unwrap();
    let mut out = Reference::new(2);
    let start = task.start_joint_positions().unwrap();
    let inputs: Vec<([f64; 2], [f64; 2])> =
        (0..3000).map(|k| if k % 97 == 5 { ([f64::NAN; 2], [0.0; 2]) } else { (start, [0.1, -0.2]) }).collect();
    let count = allocations_in(|| {
        for (k, (q, dq)) in inputs.iter().enumerate() {
            source.step(k as f64 * 1e-3, q, dq, &mut out);
        }
        source.reset();
    });
    assert_eq!(count, 0);
}

#[test]
fn torque_limited_rejects_bad_config_naming_the_field() {
    let task = PaperTask::paper();
    let make = |config: TorqueLimitedConfig| {
        let metric = ErrorMetric::new(ArmCom, task.radius).unwrap();
        TorqueLimited::new(task.joint_path(11).unwrap(), PositioningTool::nominal(), metric, config).map(|_| ())
    };
    let base = TorqueLimitedConfig::from_controller(&paper_controller_config(), 0.05, 1e-3);
    assert!(make(base.clone()).is_ok());
    let cases: Vec<(&str, TorqueLimitedConfig)> = vec![
        ("margin", TorqueLimitedConfig { margin: 1.0, ..base.clone() }),
        ("margin", TorqueLimitedConfig { margin: -0.1, ..base.clone() }),
        ("margin", TorqueLimitedConfig { margin: f64::NAN, ..base.clone() }),
        ("gain", TorqueLimitedConfig { gain: -1.0, ..base.clone() }),
        ("min_rate", TorqueLimitedConfig { min_rate: 0.0, ..base.clone() }),
        ("min_rate", TorqueLimitedConfig { min_rate: 1.5, ..base.clone() }),
        ("max_rate", TorqueLimitedConfig { max_rate: 0.5, ..base.clone() }),
        ("max_rate", TorqueLimitedConfig { max_rate: f64::INFINITY, ..base.clone() }),
        ("period", TorqueLimitedConfig { period: 0.0, ..base.clone() }),
        ("profile_samples", TorqueLimitedConfig { profile_samples: 1, ..base.clone() }),
        ("torque_limits", TorqueLimitedConfig { torque_limits: vec![250.0, -1.0], ..base.clone() }),
        ("torque_limits", TorqueLimitedConfig { torque_limits: vec![], kp: vec![], kd: vec![], ..base.clone() }),
        ("kp", TorqueLimitedConfig { kp: vec![1.0], ..base.clone() }),
        ("kd", TorqueLimitedConfig { kd: vec![1.0, f64::NAN], ..base.clone() }),
        (
            "config",
            TorqueLimitedConfig { torque_limits: vec![1.0; 3], kp: vec![1.0; 3], kd: vec![1.0; 3], ..base.clone() },
        ),
    ];
    for (field, config) in cases {
        assert_eq!(make(config).unwrap_err().field(), field);
    }
}

// ---------------------------------------------------------------------------------------------
// The error-based source's reported error.

/// With the nearest-point modification a check moves the reference to the nearest path point in
/// its window `[s, T_orig]` and reports the error against it: that of a brute force over 20,001
/// samples to within 1e-5 below (their resolution) and 0.1 % above (where the minimum lies within
/// a grid step of the window's edge the search may stop at the edge). Between checks the error is
/// against that tick's reference: so every tick's error is exactly the distance from its reference.
#[test]
fn error_scaling_reports_the_distance_from_each_ticks_reference() {
    let times = [0.0, 0.5, 1.0, 1.5, 2.0];
    let points = [0.0, 0.0, 0.3, 0.1, 0.5, 0.4, 0.6, 0.8, 0.9, 1.0];
    let path = PiecewisePath::spline(&times, &points, 2, trajscale::Boundary::Clamped).unwrap();
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };
    let (t_check, dt, scale) = (0.05, 1e-3, 0.1);
    let config = ScalerConfig { initial_check: true, ..ScalerConfig::new(2.0, t_check, policy) };
    let metric = ErrorMetric::new(JointSpace { dof: 2 }, scale).unwrap();
    let nearest = Some(NearestConfig::default());
    let tracking = TrackingScaler::new(path.clone(), TimeScaler::new(config).unwrap(), metric, nearest).unwrap();
    let mut source = ErrorScaling::new(tracking);
    let (mut out, mut last) = (Reference::new(2), Reference::new(2));
    let distance = |a: &[f64], b: &[f64]| 100.0 * ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt() / scale;
    let (mut before, mut checks) = (None, 0);
    for k in 0..2500 {
        let t = k as f64 * dt;
        // The robot lags behind the last reference and sits a little off the path.
        let q = [last.q[0] - 0.004, last.q[1] + 0.003];
        let sample = source.step(t, &q, &[0.0; 2], &mut out);
        if sample.finished {
            break;
        }
        assert!((sample.error - distance(&q, &out.q)).abs() <= 1e-12 * sample.error, "t = {t}: {sample:?}");
        // At a check (every t_check, and at t = 0), the reference is the nearest point of the window.
        if k % 50 == 0 {
            let s_window = before.map_or(0.0, |(s, rate): (f64, f64)| s + rate * dt);
            let (mut p, mut dp, mut ddp) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            let nearest = (0..=20_000)
                .map(|i| s_window + (2.0 - s_window) * i as f64 / 20_000.0)
                .map(|s| {
                    path.eval(s, &mut p, &mut dp, &mut ddp);
                    distance(&q, &p)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(sample.s >= s_window - 1e-12, "t = {t}: the window starts at {s_window}, {sample:?}");
            assert!(
                sample.error >= nearest * (1.0 - 1e-5) && sample.error <= nearest * (1.0 + 1e-3),
                "t = {t}: {} vs brute force {nearest}",
                sample.error
            );
            checks += 1;
        }
        before = Some((sample.s, sample.rate));
        last = out.clone();
    }
    assert!(checks > 20, "{checks} checks");
}
