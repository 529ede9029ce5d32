//! The governed, jerk-limited rate (docs/smooth-scaling.md): how the modes read in profile form
//! (hand-derived decisions), pause / stop / override against the textbook profile, continuity of
//! the reference as the tick shrinks, and properties over random paths, error sequences, override
//! changes and pause / resume / stop times: `|s̈|`, `|s⃛|` (finite differences of the ticks) within
//! the bounds, no joint or tool cap ever exceeded (checked on the reference itself, not on the cap
//! grid), `s` non-decreasing, a pause ends at rest on the path, a stop where it said, the
//! remaining-time bound never violated. Case count: `PROPTEST_CASES`.

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use trajscale::{
    Boundary, ErrorMetric, Governed, JointSpace, Mode, Path, PiecewisePath, Policy, RateLimits, RateMode, RateProfile,
    Reference, ScalerConfig, SpeedCaps, SpeedFactorUnit, Status, TaskMap, TimeScaler, TrackingScaler,
};

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
}

const LIMITS: RateLimits = RateLimits { rate_accel: 2.0, rate_jerk: 20.0 };

fn semi(e1: f64, e2: f64, speedup: f64, slowdown: f64) -> Policy {
    Policy::SemiConstant { e1, e2, speedup, slowdown }
}

fn governed(cfg: ScalerConfig) -> TimeScaler {
    TimeScaler::new(ScalerConfig { rate: RateMode::Governed(LIMITS), ..cfg }).unwrap()
}

/// Runs a scalar scaler at 1 kHz from `*t` to `until` with a constant error.
fn run(sc: &mut TimeScaler, t: &mut f64, until: f64, error: f64) -> trajscale::Tick {
    let mut tick = sc.update(*t, error);
    while *t < until - 1e-12 {
        *t = (*t + 1e-3).min(until);
        tick = sc.update(*t, error);
    }
    tick
}

/// The decision `a` behind the travel time the scaler reports: `T = t + (T_orig − s)/a`.
fn decision(sc: &TimeScaler, t: f64) -> f64 {
    (sc.config().duration - sc.s()) / (sc.travel_time() - t)
}

#[test]
fn absolute_mode_runs_at_the_factor_times_the_override() {
    let mut sc =
        governed(ScalerConfig { mode: Mode::Absolute, ..ScalerConfig::new(100.0, 0.05, semi(0.5, 10.0, 1.3, 0.6)) });
    let mut t = 0.0;
    let tick = run(&mut sc, &mut t, 5.0, 20.0); // e ≥ e2: slowdown
    assert!((tick.rate - 0.6).abs() < 1e-9, "{}", tick.rate);
    sc.set_override(0.5).unwrap();
    let tick = run(&mut sc, &mut t, 10.0, 0.1); // e < e1: speedup
    assert!((tick.rate - 1.3 * 0.5).abs() < 1e-9, "{}", tick.rate);
    assert_eq!(sc.speed_override(), 0.5);
    assert!((sc.speed_factor(SpeedFactorUnit::Percent) - 65.0).abs() < 1e-7);
}

#[test]
fn remaining_mode_multiplies_the_decision_at_each_check() {
    let mut sc = governed(ScalerConfig {
        mode: Mode::Remaining,
        max_rate: 1e6,
        ..ScalerConfig::new(1000.0, 0.1, semi(0.5, 10.0, 1.05, 0.77))
    });
    let mut t = 0.0;
    for k in 1..=20 {
        let tick = run(&mut sc, &mut t, 0.1 * k as f64, 0.1);
        assert!(tick.checked);
        let expected = 1.05f64.powi(k);
        assert!((decision(&sc, t) - expected).abs() < 1e-9 * expected, "check {k}: {}", decision(&sc, t));
    }
}

#[test]
fn total_mode_divides_the_travel_time_through_the_current_point() {
    let mut sc = governed(ScalerConfig::new(10.0, 0.5, semi(0.5, 10.0, 1.05, 0.77)));
    let mut t = 0.0;
    let tick = run(&mut sc, &mut t, 0.5, 20.0);
    assert!(tick.checked);
    // T_old = t_c + (T_orig − s_c)/1 at the first decision (1); T_new = T_old / 0.77.
    let t_new = (0.5 + 10.0 - tick.s) / 0.77;
    assert!((sc.travel_time() - t_new).abs() < 1e-12, "{} vs {t_new}", sc.travel_time());
    // The governed rate heads for (T_orig − s_c)/(T_new − t_c) and gets there.
    let target = (10.0 - tick.s) / (t_new - 0.5);
    let tick = run(&mut sc, &mut t, 0.99, 5.0);
    assert!((tick.rate - target).abs() < 1e-9, "{} vs {target}", tick.rate);
}

#[test]
fn the_motion_starts_at_rest_and_pause_stop_follow_the_textbook_profile() {
    let mut sc = governed(ScalerConfig::new(10.0, 0.05, semi(0.0, 1e6, 1.05, 0.77)));
    let mut t = 0.0;
    let tick = run(&mut sc, &mut t, 0.6, 1.0);
    // 0 → 1 at A = 2, J = 20: 0.6 s over 0.3 s of path (Δv/A + A/J, mean rate ½).
    assert!((tick.rate - 1.0).abs() < 1e-12 && (tick.s - 0.3).abs() < 1e-12, "{tick:?}");
    sc.pause().unwrap();
    let tick = run(&mut sc, &mut t, 1.2, 1.0);
    assert!(tick.rate == 0.0 && (tick.s - 0.6).abs() < 1e-12, "{tick:?}");
    assert!(sc.progress().paused && sc.progress().remaining_bound.is_infinite());
    let tick = run(&mut sc, &mut t, 5.0, 1.0);
    assert!(tick.rate == 0.0 && (tick.s - 0.6).abs() < 1e-12 && !tick.checked, "no check while paused");
    sc.resume().unwrap();
    let tick = run(&mut sc, &mut t, 5.6, 1.0);
    assert!((tick.rate - 1.0).abs() < 1e-12 && (tick.s - 0.9).abs() < 1e-12, "{tick:?}");
    let report = sc.stop().unwrap();
    assert!((report.t_rest - 6.2).abs() < 1e-12 && (report.s_rest - 1.2).abs() < 1e-12, "{report:?}");
    let tick = run(&mut sc, &mut t, 9.0, 1.0);
    assert!(tick.rate == 0.0 && (tick.s - 1.2).abs() < 1e-12);
    assert_eq!(sc.resume().unwrap_err().field(), "resume");
    sc.reset();
    assert_eq!(sc.update(0.0, 0.0).s, 0.0);
    assert!(!sc.progress().stopped);
}

#[test]
fn without_rate_limits_the_governor_calls_fail_naming_the_field() {
    let mut sc = TimeScaler::new(ScalerConfig::new(10.0, 0.05, semi(0.5, 10.0, 1.05, 0.77))).unwrap();
    for err in [sc.pause().unwrap_err(), sc.resume().unwrap_err(), sc.set_override(0.5).unwrap_err()] {
        assert_eq!(err.field(), "rate_limits");
    }
    assert_eq!(sc.stop().unwrap_err().field(), "rate_limits");
    let caps = SpeedCaps::from_cells(10.0, vec![1.0]).unwrap();
    assert_eq!(sc.set_caps(&caps).unwrap_err().field(), "rate_limits");
    // Progress without limits: in total mode the rate is never below min_rate.
    assert!((sc.progress().remaining_bound - 10.0 / 0.05).abs() < 1e-9);
}

#[test]
fn bad_configuration_names_the_field() {
    let cfg = ScalerConfig::new(10.0, 0.05, semi(0.5, 10.0, 1.05, 0.77));
    let bad = |l: RateLimits| TimeScaler::new(ScalerConfig { rate: RateMode::Governed(l), ..cfg }).unwrap_err().field();
    assert_eq!(bad(RateLimits { rate_accel: 0.0, rate_jerk: 1.0 }), "rate_accel");
    assert_eq!(bad(RateLimits { rate_accel: f64::NAN, rate_jerk: 1.0 }), "rate_accel");
    assert_eq!(bad(RateLimits { rate_accel: 1.0, rate_jerk: -1.0 }), "rate_jerk");
    assert_eq!(bad(RateLimits { rate_accel: 1.0, rate_jerk: f64::INFINITY }), "rate_jerk");
    // The file keys of a slew and of rate limits together name the slew; one limit alone the other.
    assert_eq!(RateMode::from_keys(Some(1.0), Some(2.0), Some(20.0)).unwrap_err().field(), "rate_slew");
    assert_eq!(RateMode::from_keys(None, Some(2.0), None).unwrap_err().field(), "rate_jerk");
    assert_eq!(RateMode::from_keys(None, None, Some(2.0)).unwrap_err().field(), "rate_accel");
    let mut sc = governed(cfg);
    for f in [-0.1, 1.1, f64::NAN] {
        assert_eq!(sc.set_override(f).unwrap_err().field(), "override");
    }
    assert_eq!(SpeedCaps::from_cells(10.0, vec![1.0, 0.0]).unwrap_err().field(), "caps");
    assert_eq!(SpeedCaps::from_cells(10.0, vec![1.0, f64::NAN]).unwrap_err().field(), "caps");
    assert_eq!(SpeedCaps::from_cells(10.0, vec![]).unwrap_err().field(), "caps");
    assert_eq!(sc.set_caps(&SpeedCaps::from_cells(9.0, vec![1.0]).unwrap()).unwrap_err().field(), "caps");
    let path = PiecewisePath::quintic(&[0.0, 0.0], &[1.0, 1.0], 10.0).unwrap();
    assert_eq!(SpeedCaps::joint_velocity(&path, &[1.0], 10).unwrap_err().field(), "joint_velocity");
    assert_eq!(SpeedCaps::joint_velocity(&path, &[1.0, 0.0], 10).unwrap_err().field(), "joint_velocity");
    assert_eq!(SpeedCaps::joint_velocity(&path, &[1.0, 1.0], 0).unwrap_err().field(), "cells");
    assert_eq!(SpeedCaps::tool_speed(&path, &PlanarArm, -1.0, 10).unwrap_err().field(), "tool_speed");
    let metric = ErrorMetric::new(JointSpace { dof: 2 }, 0.1).unwrap();
    let nearest = Some(trajscale::NearestConfig::default());
    let err = TrackingScaler::new(path.clone(), governed(cfg), metric, nearest).unwrap_err();
    assert_eq!(err.field(), "nearest");
}

#[test]
fn a_uniform_cap_is_reached_and_the_motion_rests_at_the_end() {
    let mut sc = governed(ScalerConfig::new(3.0, 0.05, semi(0.5, 10.0, 1.5, 0.77)));
    sc.set_caps(&SpeedCaps::from_cells(3.0, vec![0.7; 30]).unwrap()).unwrap();
    let (mut t, mut peak) = (0.0, 0.0f64);
    loop {
        t += 1e-3;
        let tick = sc.update(t, 0.0); // speeds up to max_rate: the cap must hold it at 0.7
        peak = peak.max(tick.rate);
        if tick.status == Status::Finished {
            assert_eq!(tick.s, 3.0);
            break;
        }
        assert!(t < 100.0, "never finished");
    }
    assert!(peak <= 0.7 * (1.0 + 1e-12) && peak > 0.7 - 1e-9, "peak {peak}");
    let p = sc.progress();
    assert!(p.finished && p.remaining == 0.0 && p.remaining_bound == 0.0 && p.fraction == 1.0);
}

/// The planar two-link arm with unit links: tool point and its Jacobian, for the tool cap.
struct PlanarArm;

impl TaskMap for PlanarArm {
    fn dof(&self) -> usize {
        2
    }
    fn dim(&self) -> usize {
        2
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        out[0] = q[0].cos() + (q[0] + q[1]).cos();
        out[1] = q[0].sin() + (q[0] + q[1]).sin();
    }
}

/// The tool's speed for joint velocities `dq` at `q`, from the arm's Jacobian written out.
fn tool_speed(q: &[f64], dq: &[f64]) -> f64 {
    let (a, b) = (q[0], q[0] + q[1]);
    let vx = -a.sin() * dq[0] - b.sin() * (dq[0] + dq[1]);
    let vy = a.cos() * dq[0] + b.cos() * (dq[0] + dq[1]);
    vx.hypot(vy)
}

// ----------------------------------------------------------------------------------------------
// Random runs

#[derive(Debug, Clone)]
enum Event {
    Override(f64),
    Pause,
    Resume,
    Stop,
}

#[derive(Debug, Clone)]
struct Setup {
    path: PiecewisePath,
    cfg: ScalerConfig,
    limits: RateLimits,
    /// Joint velocity limits as fractions of each joint's peak |θ'| (None: no joint caps).
    joint_caps: Option<Vec<f64>>,
    /// Tool speed limit as a fraction of the peak tool speed at rate 1 (2 joints only).
    tool_cap: Option<f64>,
    cells: usize,
    dt: f64,
    /// Error levels [%], one per 0.1 s of clock time, cycled.
    errors: Vec<f64>,
    /// Events at clock times [s].
    events: Vec<(f64, Event)>,
}

fn spline() -> impl Strategy<Value = PiecewisePath> {
    (2usize..=3, 3usize..=5).prop_flat_map(|(dof, n)| {
        (prop::collection::vec(0.3f64..1.0, n - 1), prop::collection::vec(-1.0f64..1.0, n * dof)).prop_map(
            move |(steps, points)| {
                let mut times = vec![0.0];
                for h in steps {
                    times.push(times.last().unwrap() + h);
                }
                PiecewisePath::spline(&times, &points, dof, Boundary::Clamped).unwrap()
            },
        )
    })
}

fn policy() -> impl Strategy<Value = Policy> {
    prop_oneof![
        (0.0f64..2.0, 2.0f64..15.0, 1.0f64..2.0, 0.2f64..=1.0).prop_map(|(e1, e2, su, sd)| semi(e1, e2, su, sd)),
        (0.5f64..10.0, 0.2f64..=1.0, 1.0f64..3.0).prop_map(|(e_ok, min_factor, max_factor)| Policy::Hyperbolic {
            e_ok,
            min_factor,
            max_factor
        }),
    ]
}

fn event() -> impl Strategy<Value = Event> {
    prop_oneof![
        4 => (0.25f64..=1.0).prop_map(Event::Override),
        1 => Just(Event::Override(0.0)),
        2 => Just(Event::Pause),
        2 => Just(Event::Resume),
        1 => Just(Event::Stop),
    ]
}

fn setup() -> impl Strategy<Value = Setup> {
    let cfg = (
        policy(),
        prop_oneof![Just(Mode::Total), Just(Mode::Remaining), Just(Mode::Absolute)],
        0.02f64..0.3,
        any::<bool>(),
        0.2f64..0.6,
        1.0f64..3.0,
    );
    let limits =
        (0.3f64..5.0, 2.0f64..100.0).prop_map(|(accel, jerk)| RateLimits { rate_accel: accel, rate_jerk: jerk });
    let caps = (prop::option::of(prop::collection::vec(0.15f64..1.5, 3)), prop::option::of(0.15f64..1.5), 20usize..600);
    let errors = prop::collection::vec(prop_oneof![8 => 0.0f64..30.0, 1 => Just(f64::NAN)], 1..30);
    let events = prop::collection::vec((0.0f64..8.0, event()), 0..6);
    let dt = prop_oneof![Just(5e-4), Just(1e-3), Just(2e-3), Just(4e-3)];
    (spline(), cfg, limits, caps, dt, errors, events).prop_map(
        |(
            path,
            (policy, mode, t_check, initial_check, min_rate, max_rate),
            limits,
            (joint, tool, cells),
            dt,
            errors,
            mut events,
        )| {
            let cfg = ScalerConfig {
                mode,
                initial_check,
                min_rate,
                max_rate,
                ..ScalerConfig::new(path.duration(), t_check, policy)
            };
            events.sort_by(|a, b| a.0.total_cmp(&b.0));
            let tool_cap = tool.filter(|_| path.dof() == 2);
            Setup { path, cfg, limits, joint_caps: joint, tool_cap, cells, dt, errors, events }
        },
    )
}

/// Peak |θ'_i| per joint and the peak tool speed at rate 1, sampled finely.
fn peaks(path: &PiecewisePath) -> (Vec<f64>, f64) {
    let dof = path.dof();
    let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let (mut joint, mut tool) = (vec![1e-9f64; dof], 1e-9f64);
    for k in 0..=4000 {
        path.eval(path.duration() * k as f64 / 4000.0, &mut q, &mut dq, &mut ddq);
        for (p, v) in joint.iter_mut().zip(&dq) {
            *p = p.max(v.abs());
        }
        if dof == 2 {
            tool = tool.max(tool_speed(&q, &dq));
        }
    }
    (joint, tool)
}

fn run_setup(su: &Setup) -> Result<(), TestCaseError> {
    let path = &su.path;
    let dof = path.dof();
    let (joint_peak, tool_peak) = peaks(path);
    let scaler = TimeScaler::new(ScalerConfig { rate: RateMode::Governed(su.limits), ..su.cfg }).unwrap();
    let metric = ErrorMetric::new(JointSpace { dof }, 1.0).unwrap();
    let mut tr = TrackingScaler::new(path.clone(), scaler, metric, None).unwrap();
    let v_joint: Option<Vec<f64>> =
        su.joint_caps.as_ref().map(|f| f.iter().zip(&joint_peak).map(|(f, p)| f * p).collect());
    let v_tool = su.tool_cap.map(|f| f * tool_peak);
    let mut caps: Option<SpeedCaps> = None;
    if let Some(v) = &v_joint {
        caps = Some(SpeedCaps::joint_velocity(path, v, su.cells).unwrap());
    }
    if let Some(v) = v_tool {
        let tool = SpeedCaps::tool_speed(path, &PlanarArm, v, su.cells).unwrap();
        caps = Some(match caps {
            Some(c) => c.min(&tool).unwrap(),
            None => tool,
        });
    }
    if let Some(c) = &caps {
        tr.set_caps(c).unwrap();
    }

    let (a_max, j_max) = (su.limits.rate_accel, su.limits.rate_jerk);
    let dt = su.dt;
    let mut out = Reference::new(dof);
    let mut q = vec![0.0; dof];
    let (mut qp, mut dqp, mut ddqp) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let (mut last_rate, mut last_accel, mut last_s) = (0.0, 0.0, 0.0);
    let mut events = su.events.iter().peekable();
    let mut paused_since: Option<f64> = None;
    let mut stop_report = None;
    let mut paused = false;
    // (tick time, bound) since the last event, for the remaining-time check.
    let mut bounds: Vec<(f64, f64)> = Vec::new();
    let mut k = 0usize;
    let finish = loop {
        k += 1;
        let t = k as f64 * dt;
        while let Some((_, e)) = events.next_if(|(at, _)| *at <= t) {
            bounds.clear();
            match *e {
                Event::Override(f) => tr.set_override(f).unwrap(),
                Event::Pause => {
                    tr.pause().unwrap();
                    paused = true;
                    paused_since.get_or_insert(t);
                }
                Event::Resume => {
                    let stopped = stop_report.is_some();
                    prop_assert_eq!(tr.resume().is_err(), stopped);
                    if !stopped {
                        paused = false;
                        paused_since = None;
                    }
                }
                Event::Stop => {
                    if stop_report.is_none() && !tr.scaler().finished() {
                        stop_report = Some((t - dt, tr.stop().unwrap()));
                    }
                }
            }
        }
        // The measured joints: the last reference, off by the error level on joint 0 (the
        // metric's scale is 1, so the offset in % of it).
        let e = su.errors[((t / 0.1) as usize) % su.errors.len()];
        q.copy_from_slice(&out.q);
        q[0] += e / 100.0;
        let tick = tr.update(t, &q, &mut out).unwrap();

        // Rate limits, by finite differences of the ticks.
        let fd_accel = (tick.rate - last_rate) / dt;
        let fd_jerk = (tick.rate_dot - last_accel) / dt;
        prop_assert!(fd_accel.abs() <= a_max * (1.0 + 1e-9) + 1e-9, "|Δṡ/dt| = {fd_accel} at t = {t}");
        prop_assert!(tick.rate_dot.abs() <= a_max * (1.0 + 1e-12), "|s̈| = {} at t = {t}", tick.rate_dot);
        prop_assert!(fd_jerk.abs() <= j_max * (1.0 + 1e-9) + 1e-9, "|Δs̈/dt| = {fd_jerk} at t = {t}");
        // s monotone, on the path; the reference is the path's, scaled.
        prop_assert!(tick.s >= last_s && tick.s <= path.duration(), "s {} after {last_s}", tick.s);
        path.eval(tick.s, &mut qp, &mut dqp, &mut ddqp);
        for j in 0..dof {
            prop_assert_eq!(out.q[j], qp[j]);
            let ddq = ddqp[j] * tick.rate * tick.rate + dqp[j] * tick.rate_dot;
            prop_assert!((out.ddq[j] - ddq).abs() <= 1e-12 * (1.0 + ddq.abs()));
        }
        // Caps, on the reference itself.
        if let Some(v) = &v_joint {
            for (j, (dq, v)) in out.dq.iter().zip(v).enumerate() {
                prop_assert!(dq.abs() <= v * (1.0 + 1e-9), "joint {j}: |dq| {dq} > {v}");
            }
        }
        if let Some(v) = v_tool {
            let speed = tool_speed(&out.q, &out.dq);
            prop_assert!(speed <= v * (1.0 + 1e-7), "tool speed {speed} > {v} at s = {}", tick.s);
        }
        // A pause ends at rest on the path: from rate ≤ max_rate and s̈ ≤ A the stop takes at
        // most A/J (s̈ to 0, the rate grows by A²/2J), then (max_rate + A²/2J)/A + A/J.
        let stop_time = 2.0 * a_max / j_max + (su.cfg.max_rate + a_max * a_max / (2.0 * j_max)) / a_max;
        if let Some(since) = paused_since.filter(|_| paused) {
            if t > since + stop_time + 2.0 * dt {
                prop_assert!(tick.rate == 0.0 && tick.rate_dot == 0.0 && tick.s == last_s, "not at rest: {tick:?}");
                prop_assert!(out.dq.iter().chain(&out.ddq).all(|v| *v == 0.0));
            }
        }
        if let Some((t0, r)) = stop_report {
            if t >= r.t_rest + dt {
                prop_assert!(tick.rate == 0.0, "still moving after the reported rest time");
                prop_assert!(
                    (tick.s - r.s_rest).abs() <= 1e-9 * (1.0 + r.s_rest),
                    "rest at {} not {}",
                    tick.s,
                    r.s_rest
                );
                prop_assert!(r.t_rest >= t0 - 1e-9);
                break None;
            }
        }
        if !paused && stop_report.is_none() {
            bounds.push((t, tr.progress().remaining_bound));
        }
        last_rate = tick.rate;
        last_accel = tick.rate_dot;
        last_s = tick.s;
        if tick.status == Status::Finished {
            prop_assert_eq!(tick.rate, 0.0);
            prop_assert_eq!(tick.s, path.duration());
            break Some(t);
        }
        // The slowest rate is min_rate · 0.25 (override), plus pauses of at most 8 s.
        if t > 8.0 + 2.0 * path.duration() / (su.cfg.min_rate * 0.25) + 10.0 {
            prop_assert!(paused, "never finished");
            break None;
        }
        // After the last event, make sure the motion can end (no pause, override > 0).
        if events.peek().is_none() && (paused || tr.scaler().speed_override() == 0.0) {
            tr.resume().ok();
            tr.set_override(1.0).unwrap();
            paused = false;
            paused_since = None;
            bounds.clear();
        }
    };
    if let Some(t_end) = finish {
        for (t, bound) in bounds {
            prop_assert!(t_end - t <= bound + dt, "remaining {} > bound {bound} at t = {t}", t_end - t);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn governed_runs_keep_every_bound(su in setup()) {
        run_setup(&su)?;
    }
}

/// The largest change of q, dq and ddq between consecutive ticks of a governed run with caps,
/// a speed-up, a slow-down and override changes, at tick `dt`.
fn largest_jumps(dt: f64) -> [f64; 3] {
    let times = [0.0, 0.8, 1.7, 2.5, 3.6];
    let points = [0.0, 0.0, 0.8, -0.5, -0.3, 0.9, 0.6, 0.2, 1.0, -0.4];
    let path = PiecewisePath::spline(&times, &points, 2, Boundary::Clamped).unwrap();
    let cfg = ScalerConfig { mode: Mode::Remaining, ..ScalerConfig::new(3.6, 0.05, semi(0.5, 10.0, 1.2, 0.7)) };
    let metric = ErrorMetric::new(JointSpace { dof: 2 }, 1.0).unwrap();
    let mut tr = TrackingScaler::new(path.clone(), governed(cfg), metric, None).unwrap();
    tr.set_caps(&SpeedCaps::joint_velocity(&path, &[0.9, 0.9], 400).unwrap()).unwrap();
    let (mut out, mut prev) = (Reference::new(2), Reference::new(2));
    let mut jumps = [0.0f64; 3];
    let mut q = [0.0; 2];
    let steps = (8.0 / dt).round() as usize;
    for k in 1..=steps {
        let t = k as f64 * dt;
        if (t - 2.0).abs() < dt / 2.0 {
            tr.set_override(0.4).unwrap();
        }
        if (t - 3.0).abs() < dt / 2.0 {
            tr.set_override(1.0).unwrap();
        }
        let e = if ((t / 0.7) as usize).is_multiple_of(2) { 0.1 } else { 20.0 };
        q[0] = out.q[0] + e / 100.0;
        q[1] = out.q[1];
        prev.clone_from(&out);
        tr.update(t, &q, &mut out).unwrap();
        if k > 1 {
            for (jump, (a, b)) in jumps.iter_mut().zip([(&out.q, &prev.q), (&out.dq, &prev.dq), (&out.ddq, &prev.ddq)])
            {
                *jump = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(*jump, f64::max);
            }
        }
    }
    jumps
}

#[test]
fn the_reference_is_continuous_its_jumps_shrink_with_the_tick() {
    let coarse = largest_jumps(4e-3);
    let fine = largest_jumps(1e-3);
    for (i, name) in ["q_ref", "dq_ref", "ddq_ref"].iter().enumerate() {
        // Continuous with bounded derivative: a quarter of the tick, about a quarter of the jump.
        assert!(fine[i] <= 0.35 * coarse[i], "{name}: {} at 1 ms vs {} at 4 ms", fine[i], coarse[i]);
    }
}

#[test]
fn the_stop_profile_is_the_time_optimal_one() {
    // A stop from a cruise at 1.5: Δv = 1.5 ≥ A²/J, so 1.5/A + A/J = 0.85 s and 0.75·0.85 s of path.
    let p = RateProfile::new(1.5, 0.0, 0.0, LIMITS.rate_accel, LIMITS.rate_jerk);
    assert!((p.duration() - 0.85).abs() < 1e-12 && (p.distance() - 0.6375).abs() < 1e-12);
    let mut sc =
        governed(ScalerConfig { mode: Mode::Absolute, ..ScalerConfig::new(100.0, 0.05, semi(0.5, 10.0, 1.5, 0.77)) });
    let mut t = 0.0;
    let tick = run(&mut sc, &mut t, 3.0, 0.0);
    assert!((tick.rate - 1.5).abs() < 1e-12);
    let report = sc.stop().unwrap();
    assert!((report.t_rest - 3.85).abs() < 1e-12 && (report.s_rest - (tick.s + 0.6375)).abs() < 1e-12);
}
