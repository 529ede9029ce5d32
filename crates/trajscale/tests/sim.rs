//! The simulation engine for any number of joints: a 3-joint set of point masses against the
//! quintic's analytic torque peak, the trace's shape and finish time, a summary that stays true
//! when errors are not finite or a source pauses, the interrupt hook, and runs refused for size.

use trajscale::{
    simulate, ComputedTorque, Controller, Dynamics, Error, ErrorMetric, Faults, FixedTiming, IndependentPid,
    JointSpace, PdConfig, PdGravity, PidConfig, PiecewisePath, Plant, Reference, ReferenceSource, SimConfig,
    SourceSample, Trace,
};

const DT: f64 = 1e-3;

/// Independent point masses `m_i` [kg] on prismatic joints, no gravity: `τ = diag(m)·q̈`.
#[derive(Debug, Clone)]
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

const MASSES: [f64; 3] = [2.0, 0.5, 1.0];
const START: [f64; 3] = [0.0, 0.3, -0.2];
const GOAL: [f64; 3] = [0.4, -0.3, 0.1];
const DURATION: f64 = 1.5;

/// Computed torque on the exact model along a rest-to-rest quintic from its start, at its own
/// timing, with `limits` for controller and plant.
fn run_masses(limits: &[f64], faults: &Faults, interrupt: &dyn Fn() -> bool) -> (Result<(), Error>, Trace) {
    let path = PiecewisePath::quintic(&START, &GOAL, DURATION).unwrap();
    let mut source = FixedTiming::new(path, ErrorMetric::new(JointSpace { dof: 3 }, 1.0).unwrap());
    let model = Masses(MASSES.to_vec());
    let mut controller = ComputedTorque::new(model.clone(), PidConfig::triple_pole(10.0, limits).unwrap()).unwrap();
    let cfg = SimConfig { extra_time: 0.5, ..SimConfig::new(limits, DURATION + 1.0) };
    let mut trace = Trace::default();
    let task = JointSpace { dof: 3 };
    let result = simulate(
        &Plant::new(model),
        &mut controller,
        &mut source,
        &task,
        &START,
        &[0.0; 3],
        &cfg,
        faults,
        &mut trace,
        interrupt,
    );
    (result, trace)
}

#[test]
fn three_joints_track_a_quintic_with_its_analytic_torque_peak() {
    let (result, trace) = run_masses(&[100.0; 3], &Faults::default(), &|| false);
    result.unwrap();
    // One row per tick over the motion and the extra time; every matrix column 3 wide.
    let ticks = ((DURATION + 0.5) / DT).round() as usize + 1;
    assert_eq!((trace.len(), trace.dof, trace.dim), (ticks, 3, 3));
    for column in [&trace.q, &trace.q_ref, &trace.tau, &trace.p, &trace.p_ref] {
        assert_eq!(column.len(), 3 * ticks);
    }
    assert_eq!(trace.finish_time, Some(1500.0 * DT));
    let summary = trace.summary(DT);
    assert!(summary.finished && summary.travel_time == 1500.0 * DT, "{summary:?}");
    // A rest-to-rest quintic over T peaks at |q̈| = (10/√3)·|Δ|/T²: with the exact model and no
    // error the torque is m·q̈_ref, up to the zero-order hold's small error.
    assert_eq!(summary.max_torque.len(), 3);
    for i in 0..3 {
        let peak = MASSES[i] * 10.0 / 3f64.sqrt() * (GOAL[i] - START[i]).abs() / (DURATION * DURATION);
        assert!((summary.max_torque[i] - peak).abs() < 2e-3 * peak, "joint {i}: {} vs {peak}", summary.max_torque[i]);
    }
    // Errors in % of 1 m: below 50 µm, the zero-order hold's.
    assert!(
        summary.max_error < 5e-3 && summary.non_finite_errors == 0 && summary.saturation_time == 0.0,
        "{summary:?}"
    );
    // The task path of the identity map is the joint path: its length is at least the straight line.
    let line = START.iter().zip(&GOAL).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    assert!(summary.path_length >= line * (1.0 - 1e-6) && summary.path_length < line * 1.001, "{summary:?}");
}

/// Every controller plugs into the same loop (here as `Box<dyn Controller>`): the feedback-only
/// laws lag the moving reference (errors over 100 times the computed-torque law's, which has the
/// exact model), yet each brings the masses to the goal, to 1 µm, within the 1.5 s extra time.
#[test]
fn every_controller_runs_in_the_loop_and_reaches_the_goal() {
    let limits = [100.0; 3];
    let pid = PidConfig::triple_pole(10.0, &limits).unwrap().times_inertia(&MASSES).unwrap();
    let pd = PdConfig {
        kp: MASSES.iter().map(|m| 400.0 * m).collect(),
        kd: MASSES.iter().map(|m| 40.0 * m).collect(),
        torque_limits: limits.to_vec(),
    };
    let laws: Vec<(&str, Box<dyn Controller>)> = vec![
        (
            "computed torque",
            Box::new(
                ComputedTorque::new(Masses(MASSES.to_vec()), PidConfig::triple_pole(10.0, &limits).unwrap()).unwrap(),
            ),
        ),
        ("independent PID", Box::new(IndependentPid::new(pid).unwrap())),
        ("PD + gravity", Box::new(PdGravity::new(Masses(MASSES.to_vec()), pd).unwrap())),
    ];
    let mut motion_error = f64::NAN;
    for (name, mut controller) in laws {
        let path = PiecewisePath::quintic(&START, &GOAL, DURATION).unwrap();
        let mut source = FixedTiming::new(path, ErrorMetric::new(JointSpace { dof: 3 }, 1.0).unwrap());
        let cfg = SimConfig { extra_time: 1.5, ..SimConfig::new(&limits, DURATION + 2.0) };
        let (task, faults, mut trace) = (JointSpace { dof: 3 }, Faults::default(), Trace::default());
        let plant = Plant::new(Masses(MASSES.to_vec()));
        simulate(&plant, &mut controller, &mut source, &task, &START, &[0.0; 3], &cfg, &faults, &mut trace, &|| false)
            .unwrap();
        let summary = trace.summary(DT);
        let last = &trace.q[trace.q.len() - 3..];
        let miss = last.iter().zip(&GOAL).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        if name == "computed torque" {
            motion_error = summary.max_error;
        } else {
            assert!(summary.max_error > 100.0 * motion_error, "{name} lags: {summary:?}");
        }
        assert!(summary.finished && miss < 1e-6, "{name}: misses the goal by {miss} m");
    }
}

#[test]
fn summary_counts_errors_that_are_not_finite_and_never_reports_zero_for_none() {
    // The sensor fails for the whole run: no error is finite, so no error figure is 0.
    let whole = Faults { dropout: Some([0.0, 1e9]), ..Faults::default() };
    let (result, trace) = run_masses(&[100.0; 3], &whole, &|| false);
    result.unwrap();
    let summary = trace.summary(DT);
    assert_eq!(summary.non_finite_errors, trace.len());
    assert!(summary.max_error.is_nan() && summary.max_error_2nd_half.is_nan() && summary.rms_error.is_nan());
    assert!(trace.max_error_between(0.0, 1.0).is_nan());
    // A dropout of 0.2 s: exactly its ticks are counted, the rest still give the figures.
    let part = Faults { dropout: Some([0.5, 0.7]), ..Faults::default() };
    let (result, trace) = run_masses(&[100.0; 3], &part, &|| false);
    result.unwrap();
    let summary = trace.summary(DT);
    let in_dropout = trace.t.iter().filter(|t| (0.5..0.7).contains(*t)).count();
    assert!((199..=201).contains(&in_dropout));
    assert_eq!(summary.non_finite_errors, in_dropout);
    assert!(summary.max_error.is_finite() && summary.rms_error.is_finite(), "{summary:?}");
    // An empty trace: no ticks, the torque column still one entry per joint.
    let empty = Trace { dof: 3, ..Trace::default() }.summary(DT);
    assert!(!empty.finished && empty.max_torque == vec![0.0; 3]);
}

/// A source that stands still (rate 0) for its first `pause` [s], then runs a 1 s line; it
/// never reports the end if `ends` is false.
struct Pausing {
    pause: f64,
    ends: bool,
}

impl ReferenceSource for Pausing {
    fn dof(&self) -> usize {
        1
    }
    fn reset(&mut self) {}
    fn step(&mut self, t: f64, _q: &[f64], _dq: &[f64], out: &mut Reference) -> SourceSample {
        let s = (t - self.pause).clamp(0.0, 1.0);
        out.q[0] = s;
        out.dq[0] = 0.0;
        out.ddq[0] = 0.0;
        let finished = self.ends && s >= 1.0;
        let rate = if t < self.pause || finished { 0.0 } else { 1.0 };
        SourceSample { s, rate, travel_time: self.pause + 1.0, error: 0.0, finished }
    }
}

fn run_pausing(source: &mut Pausing) -> Trace {
    let model = Masses(vec![1.0]);
    let mut controller = ComputedTorque::new(model.clone(), PidConfig::triple_pole(10.0, &[50.0]).unwrap()).unwrap();
    let cfg = SimConfig::new(&[50.0], 2.0);
    let mut trace = Trace::default();
    let (task, faults) = (JointSpace { dof: 1 }, Faults::default());
    simulate(&Plant::new(model), &mut controller, source, &task, &[0.0], &[0.0], &cfg, &faults, &mut trace, &|| false)
        .unwrap();
    trace
}

#[test]
fn finished_comes_from_the_source_not_from_a_zero_rate() {
    // Rate 0 during the pause is not the end: the end is at pause + 1 s.
    let trace = run_pausing(&mut Pausing { pause: 0.3, ends: true });
    let summary = trace.summary(DT);
    assert!(summary.finished && (summary.travel_time - 1.3).abs() < 1e-9, "{summary:?}");
    // A source that never reports the end leaves the run unfinished, whatever its rate.
    let trace = run_pausing(&mut Pausing { pause: 0.3, ends: false });
    let summary = trace.summary(DT);
    assert!(!summary.finished && trace.finish_time.is_none() && summary.travel_time == 1.3, "{summary:?}");
    assert_eq!(trace.len(), 2001, "runs to max_time");
}

#[test]
fn the_interrupt_hook_stops_a_run_between_ticks() {
    // Called every 1000 ticks (never at the first): 2500 ticks call it twice.
    let calls = std::cell::Cell::new(0);
    let (result, trace) = run_masses(&[100.0; 3], &Faults::default(), &|| {
        calls.set(calls.get() + 1);
        false
    });
    result.unwrap();
    assert_eq!((trace.len(), calls.get()), (2001, 2));
    // `true` at the second call stops the run there, with the ticks so far kept.
    let calls = std::cell::Cell::new(0);
    let (result, trace) = run_masses(&[100.0; 3], &Faults::default(), &|| {
        calls.set(calls.get() + 1);
        calls.get() == 2
    });
    let err = result.unwrap_err();
    assert!(matches!(err, Error::Interrupted { t } if (t - 2.0).abs() < 1e-12), "{err:?}");
    assert_eq!((err.field(), err.code(), trace.len()), ("interrupt", -8, 2000));
}

#[test]
fn runs_too_long_for_a_trace_are_refused_before_they_start() {
    let path = PiecewisePath::quintic(&[0.0], &[1.0], 1.0).unwrap();
    let mut source = FixedTiming::new(path, ErrorMetric::new(JointSpace { dof: 1 }, 1.0).unwrap());
    let model = Masses(vec![1.0]);
    let mut controller = ComputedTorque::new(model.clone(), PidConfig::triple_pole(10.0, &[5.0]).unwrap()).unwrap();
    let (task, faults) = (JointSpace { dof: 1 }, Faults::default());
    let mut trace = Trace::default();
    // 10⁹ ticks: more than MAX_TICKS, refused naming max_time, without simulating anything.
    for cfg in [SimConfig::new(&[5.0], 1e6), SimConfig { dt: 1e-9, ..SimConfig::new(&[5.0], 1.0) }] {
        let err = simulate(
            &Plant::new(model.clone()),
            &mut controller,
            &mut source,
            &task,
            &[0.0],
            &[0.0],
            &cfg,
            &faults,
            &mut trace,
            &|| false,
        )
        .unwrap_err();
        assert_eq!(err.field(), "max_time", "{err}");
        assert!(err.to_string().contains("dt"), "{err}");
        assert!(trace.is_empty());
    }
    // A trace no memory can hold is an error, not an abort.
    let err = Trace::with_capacity(3, 3, usize::MAX / 2).unwrap_err();
    assert_eq!(err.field(), "ticks");
    assert_eq!(Trace::with_capacity(3, 2, 10).unwrap().q.capacity(), 30);
}
