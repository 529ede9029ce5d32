//! Invariants of `docs/algorithm.md` over random configurations, error sequences (with NaN and
//! ±inf) and clocks (with steps back, repeats, NaN and ±inf), plus a second implementation of the
//! check (a plain reference model of eqs. 24-29 with the spec's clamp) that the scaler must agree
//! with. Case count: `PROPTEST_CASES` (default 256).

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use trajscale::{
    Boundary, ErrorMetric, JointSpace, Measurement, Mode, NearestConfig, NearestGrid, Path, PiecewisePath, Policy,
    RateMode, Reference, ScalerConfig, Status, Tick, TimeScaler, TrackingScaler, CHECK_SLACK,
};

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
}

fn proptest_config() -> ProptestConfig {
    ProptestConfig::with_cases(cases())
}

// ----------------------------------------------------------------------------------------------
// Strategies

#[derive(Debug, Clone, Copy)]
enum Clock {
    /// Forward by dt ≥ 0 (0: the same instant again, which is allowed).
    Step(f64),
    /// Backwards by this much: must be ignored.
    Back(f64),
    Nan,
    Inf,
    NegInf,
}

fn clock_step() -> impl Strategy<Value = Clock> {
    prop_oneof![
        12 => (1e-4f64..0.05).prop_map(Clock::Step),
        3 => (0.05f64..1.5).prop_map(Clock::Step),
        1 => Just(Clock::Step(0.0)),
        1 => (1e-12f64..1.0).prop_map(Clock::Back),
        1 => Just(Clock::Nan),
        1 => Just(Clock::Inf),
        1 => Just(Clock::NegInf),
    ]
}

/// A clock sequence that always makes progress (one guaranteed forward step per cycle).
fn clocks() -> impl Strategy<Value = Vec<Clock>> {
    prop::collection::vec(clock_step(), 1..40).prop_map(|mut v| {
        v.push(Clock::Step(0.01));
        v
    })
}

fn error_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => 0.0f64..30.0,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
}

fn policy() -> impl Strategy<Value = Policy> {
    prop_oneof![
        (0.0f64..5.0, 0.01f64..20.0, 1.0f64..3.0, 0.05f64..=1.0)
            .prop_map(|(e1, de, speedup, slowdown)| { Policy::SemiConstant { e1, e2: e1 + de, speedup, slowdown } }),
        (0.01f64..10.0, 0.05f64..=1.0, 1.0f64..5.0)
            .prop_map(|(e_ok, min_factor, max_factor)| { Policy::Hyperbolic { e_ok, min_factor, max_factor } }),
    ]
}

fn mode() -> impl Strategy<Value = Mode> {
    prop_oneof![Just(Mode::Total), Just(Mode::Remaining), Just(Mode::Absolute)]
}

fn scaler_config() -> impl Strategy<Value = ScalerConfig> {
    (
        0.1f64..10.0,
        prop_oneof![0.005f64..0.1, 0.1f64..2.0],
        policy(),
        mode(),
        any::<bool>(),
        0.05f64..=1.0,
        1.0f64..6.0,
        prop::option::of(0.05f64..20.0),
    )
        .prop_map(|(duration, t_check, policy, mode, initial_check, min_rate, max_rate, rate_slew)| ScalerConfig {
            duration,
            t_check,
            policy,
            mode,
            initial_check,
            min_rate,
            max_rate,
            rate: RateMode::from_keys(rate_slew, None, None).unwrap(),
            ..ScalerConfig::default()
        })
}

// ----------------------------------------------------------------------------------------------
// Reference model of the check (no rate_slew): a second implementation written from the spec.

/// The spec's factor, written independently of `Policy::factor`.
fn spec_factor(policy: &Policy, e: f64) -> f64 {
    match *policy {
        Policy::SemiConstant { e1, e2, speedup, slowdown } => {
            if e.is_nan() || e.is_infinite() || e >= e2 {
                slowdown
            } else if e < e1 {
                speedup
            } else {
                1.0
            }
        }
        Policy::Hyperbolic { e_ok, min_factor, max_factor } => {
            if !e.is_finite() {
                min_factor
            } else if e == 0.0 {
                max_factor
            } else {
                (e_ok / e).max(min_factor).min(max_factor)
            }
        }
        Policy::SpeedAware(_) => unreachable!("the strategy below generates only the paper's policies"),
    }
}

/// State of the reference model: the map through (t_c, s_c) with rate a, and the travel time.
struct Model {
    cfg: ScalerConfig,
    a: f64,
    t_c: f64,
    s_c: f64,
    travel: f64,
}

impl Model {
    fn new(cfg: ScalerConfig) -> Self {
        Self { cfg, a: 1.0, t_c: 0.0, s_c: 0.0, travel: cfg.duration }
    }

    fn s(&self, t: f64) -> f64 {
        (self.s_c + self.a * (t - self.t_c)).min(self.cfg.duration)
    }

    /// Steps 1-4 at clock time t with factor c.
    fn check(&mut self, t: f64, c: f64) {
        let s = self.s(t);
        let rem = self.cfg.duration - s;
        let t_new = match self.cfg.mode {
            Mode::Total => self.travel / c,
            Mode::Remaining => t + (self.travel - t) / c,
            Mode::Absolute => t + rem / c,
        };
        // Eq. 28 (T_new ≤ t_c counts as above max_rate), then the clamp and T from the clamped rate.
        let a = if t_new > t { rem / (t_new - t) } else { f64::INFINITY };
        self.a = a.max(self.cfg.min_rate).min(self.cfg.max_rate);
        self.travel = t + rem / self.a;
        self.t_c = t;
        self.s_c = s;
    }
}

// ----------------------------------------------------------------------------------------------
// The scalar scaler

fn run_scaler(cfg: ScalerConfig, errors: &[f64], clocks: &[Clock]) -> Result<(), TestCaseError> {
    let dur = cfg.duration;
    let tol = 1e-9 * (1.0 + dur);
    // Finish bound. Every rate the scaler ever uses is ≥ min_rate: it starts at 1 ≥ min_rate, each
    // check clamps the new rate to [min_rate, max_rate], and a slew ramp only moves between two
    // such rates. The map is continuous at checks and s(0) = 0 (first update at t = 0), so
    // s(t) ≥ min_rate·t and s = T_orig by t = T_orig/min_rate. No T_check slack is needed: the
    // clamp applies at the check itself, not one period later. A tick is only an observation, so
    // the claim is "every tick at t ≥ T_orig/min_rate reports Finished", with a 1e-9 relative
    // allowance for the rounding of s = a·t + b accumulated over many checks.
    let bound = dur / cfg.min_rate;
    let finish_by = bound * (1.0 + 1e-9) + 1e-9;
    let mut sc = TimeScaler::new(cfg).map_err(|e| TestCaseError::fail(format!("{e}")))?;
    let mut model = (cfg.rate.slew().is_none()).then(|| Model::new(cfg));
    let mut next_k: u64 = 1; // the next regular check is at next_k·T_check

    let mut calls = 0;
    let mut arg = f64::NAN;
    let first_err = errors[0];
    let mut prev = sc.update_with(0.0, |s_c| {
        calls += 1;
        arg = s_c;
        Measurement::error(first_err)
    });
    prop_assert_eq!(prev.checked, cfg.initial_check, "initial check iff configured");
    prop_assert_eq!(calls, prev.checked as usize);
    prop_assert_eq!(prev.s, 0.0);
    if prev.checked {
        prop_assert_eq!(arg, 0.0);
        // The initial check may only lengthen the motion.
        prop_assert!(prev.rate <= 1.0 + 1e-12, "initial check sped up: {}", prev.rate);
        prop_assert!(sc.travel_time() >= dur * (1.0 - 1e-12));
        if let Some(m) = model.as_mut() {
            m.check(0.0, spec_factor(&cfg.policy, first_err).min(1.0));
        }
    }
    let mut t_prev = 0.0f64;
    let mut finished_seen = false;
    let mut i = 0usize;
    let mut after_finish = 0;
    loop {
        i += 1;
        prop_assert!(i < 2_000_000, "runaway loop");
        let err = errors[i % errors.len()];
        let t_in = match clocks[i % clocks.len()] {
            Clock::Step(dt) => t_prev + dt,
            Clock::Back(d) => t_prev - d,
            Clock::Nan => f64::NAN,
            Clock::Inf => f64::INFINITY,
            Clock::NegInf => f64::NEG_INFINITY,
        };
        let before = (sc.s(), sc.rate(), sc.offset(), sc.travel_time(), sc.finished());
        calls = 0;
        arg = f64::NAN;
        let tick = sc.update_with(t_in, |s_c| {
            calls += 1;
            arg = s_c;
            Measurement::error(err)
        });
        // All outputs finite, s in range.
        prop_assert!(tick.s.is_finite() && tick.rate.is_finite() && tick.rate_dot.is_finite(), "{tick:?}");
        prop_assert!(sc.offset().is_finite() && sc.travel_time().is_finite());
        prop_assert!((0.0..=dur).contains(&tick.s), "s = {} outside [0, {dur}]", tick.s);

        let valid = t_in.is_finite() && t_in >= t_prev;
        if !valid {
            prop_assert_eq!(tick.status, Status::ClockIgnored, "t = {} after {}", t_in, t_prev);
            prop_assert!(!tick.checked);
            prop_assert_eq!(calls, 0);
            prop_assert_eq!((tick.s, tick.rate, tick.rate_dot), (prev.s, prev.rate, prev.rate_dot));
            let after = (sc.s(), sc.rate(), sc.offset(), sc.travel_time(), sc.finished());
            prop_assert_eq!(before, after, "state changed on an ignored clock");
            continue;
        }
        prop_assert!(tick.status != Status::ClockIgnored);
        let dt = t_in - t_prev;

        // s is non-decreasing and, once finished, stays finished at the end at rest.
        prop_assert!(tick.s >= prev.s, "s went back: {} → {}", prev.s, tick.s);
        if finished_seen {
            prop_assert_eq!(tick.status, Status::Finished);
        }
        if tick.status == Status::Finished {
            finished_seen = true;
            prop_assert_eq!(tick.s, dur);
            prop_assert_eq!((tick.rate, tick.rate_dot), (0.0, 0.0));
        } else {
            let (lo, hi) = (cfg.min_rate * (1.0 - 1e-12), cfg.max_rate * (1.0 + 1e-12));
            prop_assert!(
                tick.rate >= lo && tick.rate <= hi,
                "rate {} outside [{}, {}]",
                tick.rate,
                cfg.min_rate,
                cfg.max_rate
            );
        }
        if t_in >= finish_by {
            prop_assert_eq!(
                tick.status,
                Status::Finished,
                "not finished at t = {} ≥ T_orig/min_rate = {}",
                t_in,
                bound
            );
        }

        // Continuity: between two ticks s moves by the rate(s) in force, never jumps (this is the
        // continuity of the map at every check, since no nearest-point replacement is used).
        let ds = tick.s - prev.s;
        match cfg.rate.slew() {
            None => {
                prop_assert_eq!(tick.rate_dot, 0.0);
                if tick.status == Status::Working {
                    prop_assert!((ds - prev.rate * dt).abs() <= tol, "ds {} vs a·dt {}", ds, prev.rate * dt);
                } else {
                    prop_assert!(ds <= prev.rate * dt + tol);
                }
            }
            Some(slew) => {
                prop_assert!(tick.rate_dot == 0.0 || tick.rate_dot.abs() == slew, "rate_dot {}", tick.rate_dot);
                if tick.status == Status::Working {
                    let (r0, r1) = (prev.rate.min(tick.rate), prev.rate.max(tick.rate));
                    prop_assert!(
                        ds >= r0 * dt - tol && ds <= r1 * dt + tol,
                        "ds {} not in [{}, {}]",
                        ds,
                        r0 * dt,
                        r1 * dt
                    );
                    prop_assert!((tick.rate - prev.rate).abs() <= slew * dt * (1.0 + 1e-9) + 1e-12, "|ȧ| > slew");
                } else {
                    prop_assert!(ds <= cfg.max_rate * dt + tol);
                }
            }
        }

        // Checks fire exactly at the due instants (k·T_check, 1e-9 slack), once, with s_c = s.
        let due = t_in >= next_k as f64 * cfg.t_check - CHECK_SLACK;
        let finished_before_check = tick.status == Status::Finished && !tick.checked;
        if due && !finished_before_check {
            prop_assert!(tick.checked, "check due at t = {} (k = {}) did not fire", t_in, next_k);
        } else {
            prop_assert!(!tick.checked, "unexpected check at t = {}", t_in);
        }
        prop_assert_eq!(calls, tick.checked as usize);
        if tick.checked {
            prop_assert_eq!(arg, tick.s, "measure gets the current reference's s");
            while next_k as f64 * cfg.t_check - CHECK_SLACK <= t_in {
                next_k += 1;
            }
        }

        // Agreement with the reference model (no slew).
        if let Some(m) = model.as_mut() {
            let s_model = m.s(t_in);
            if (s_model - dur).abs() <= 1e-7 * (1.0 + dur) || (tick.s - dur).abs() <= 1e-7 * (1.0 + dur) {
                // At the very end rounding may decide "finished" on either side; stop comparing.
                model = None;
            } else {
                prop_assert!((tick.s - s_model).abs() <= tol, "s {} vs model {}", tick.s, s_model);
                prop_assert_eq!(tick.status, Status::Working);
                if tick.checked {
                    m.check(t_in, spec_factor(&cfg.policy, err));
                    let rem = dur - s_model;
                    if rem > 1e-6 * (1.0 + dur) {
                        prop_assert!((tick.rate - m.a).abs() <= 1e-7 * m.a, "rate {} vs model {}", tick.rate, m.a);
                        prop_assert!(
                            (sc.travel_time() - m.travel).abs() <= 1e-7 * (1.0 + m.travel),
                            "travel time {} vs model {}",
                            sc.travel_time(),
                            m.travel
                        );
                        // T = (T_orig − b)/a (eq. 23 at the end).
                        let b = sc.offset();
                        prop_assert!((sc.travel_time() - (dur - b) / tick.rate).abs() <= 1e-7 * (1.0 + m.travel));
                    }
                }
            }
        }

        prev = tick;
        t_prev = t_in;
        if finished_seen {
            after_finish += 1;
            if after_finish > 20 && t_prev > finish_by {
                break;
            }
        }
        if t_prev > finish_by + 10.0 {
            break;
        }
    }
    prop_assert!(finished_seen, "never finished (bound {})", bound);
    Ok(())
}

proptest! {
    #![proptest_config(proptest_config())]

    #[test]
    fn scaler_invariants(cfg in scaler_config(), errors in prop::collection::vec(error_value(), 1..40), clocks in clocks()) {
        run_scaler(cfg, &errors, &clocks)?;
    }

    /// The factor of every policy is in [slowest, largest], the slowest for non-finite errors,
    /// and non-increasing in the error.
    #[test]
    fn factor_is_bounded_and_monotone(p in policy(), e0 in 0.0f64..50.0, de in 0.0f64..50.0) {
        let (lo, hi) = match p {
            Policy::SemiConstant { speedup, slowdown, .. } => (slowdown, speedup),
            Policy::Hyperbolic { min_factor, max_factor, .. } => (min_factor, max_factor),
            Policy::SpeedAware(_) => unreachable!("the strategy generates only the paper's policies"),
        };
        let (c0, c1) = (p.factor(e0), p.factor(e0 + de));
        prop_assert!(c0 >= lo && c0 <= hi);
        prop_assert!(c1 <= c0, "factor increased with the error");
        prop_assert_eq!(c0, spec_factor(&p, e0));
        for e in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            prop_assert_eq!(p.factor(e), lo);
        }
    }
}

// ----------------------------------------------------------------------------------------------
// The tracking form on random spline paths

fn spline_strategy() -> impl Strategy<Value = PiecewisePath> {
    (1usize..4, 3usize..9, any::<bool>()).prop_flat_map(|(dof, n, natural)| {
        (prop::collection::vec(0.2f64..1.5, n - 1), prop::collection::vec(-1.0f64..1.0, n * dof)).prop_map(
            move |(gaps, points)| {
                let mut times = vec![0.0];
                for g in gaps {
                    times.push(times.last().unwrap() + g);
                }
                let b = if natural { Boundary::Natural } else { Boundary::Clamped };
                PiecewisePath::spline(&times, &points, dof, b).unwrap()
            },
        )
    })
}

/// What the robot reports at a tick.
#[derive(Debug, Clone, Copy)]
enum Robot {
    /// On the path at this fraction of T, plus a constant offset on every joint.
    OnPath(f64, f64),
    /// Near the current reference, offset by this much.
    NearRef(f64),
    Nan,
    Inf,
}

fn robot() -> impl Strategy<Value = Robot> {
    prop_oneof![
        4 => (0.0f64..=1.0, -0.05f64..0.05).prop_map(|(f, d)| Robot::OnPath(f, d)),
        6 => (-0.3f64..0.3).prop_map(Robot::NearRef),
        1 => Just(Robot::Nan),
        1 => Just(Robot::Inf),
    ]
}

fn eval3(path: &impl Path, s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = path.dof();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    path.eval(s, &mut q, &mut dq, &mut ddq);
    (q, dq, ddq)
}

fn robot_q(r: Robot, path: &impl Path, last: &Reference) -> Vec<f64> {
    match r {
        Robot::OnPath(f, d) => eval3(path, f * path.duration()).0.iter().map(|q| q + d).collect(),
        Robot::NearRef(d) => last.q.iter().map(|q| q + d).collect(),
        Robot::Nan => vec![f64::NAN; path.dof()],
        Robot::Inf => vec![f64::INFINITY; path.dof()],
    }
}

/// A bound on |θ'| over the path: the sampled maximum plus max|θ''| times the sampling step
/// (mean value theorem), so it holds between the samples too.
fn slope_bound(path: &impl Path) -> f64 {
    let n = 4000;
    let h = path.duration() / n as f64;
    let (mut d1, mut d2) = (0.0f64, 0.0f64);
    for i in 0..=n {
        let (_, dq, ddq) = eval3(path, i as f64 * h);
        d1 = dq.iter().fold(d1, |m, v| m.max(v.abs()));
        d2 = ddq.iter().fold(d2, |m, v| m.max(v.abs()));
    }
    d1 + d2 * h
}

fn run_tracking(
    path: PiecewisePath,
    cfg: ScalerConfig,
    nearest: Option<NearestConfig>,
    robots: &[Robot],
    steps: &[f64],
) -> Result<(), TestCaseError> {
    let dof = path.dof();
    let dur = path.duration();
    let cfg = ScalerConfig { duration: dur, ..cfg };
    let lip = slope_bound(&path);
    let metric = ErrorMetric::new(JointSpace { dof }, 0.5).unwrap();
    let mut tr = TrackingScaler::new(path.clone(), TimeScaler::new(cfg).unwrap(), metric, nearest).unwrap();
    let mut out = Reference::new(dof);
    let mut prev_out = out.clone();
    let mut prev: Option<Tick> = None;
    let mut t = 0.0;
    let mut t_prev = 0.0;
    let bound = dur / cfg.min_rate * (1.0 + 1e-9) + 1e-9;
    let back = nearest.map_or(0.0, |n| n.back);
    for i in 0..1_000_000usize {
        let q = robot_q(robots[i % robots.len()], &path, &out);
        let tick = tr.update(t, &q, &mut out).map_err(|e| TestCaseError::fail(format!("{e}")))?;
        prop_assert!(
            out.q.iter().chain(&out.dq).chain(&out.ddq).all(|v| v.is_finite()),
            "non-finite reference {out:?}"
        );
        prop_assert!((0.0..=dur).contains(&tick.s));
        // Eqs. 13-15: q = θ(s), dq = θ'(s)·a, ddq = θ''(s)·a² + θ'(s)·ȧ; at rest once finished.
        let (q_s, dq_s, ddq_s) = eval3(&path, tick.s);
        for j in 0..dof {
            prop_assert_eq!(out.q[j], q_s[j]);
            let (a, ad) = if tick.status == Status::Finished { (0.0, 0.0) } else { (tick.rate, tick.rate_dot) };
            prop_assert!((out.dq[j] - dq_s[j] * a).abs() <= 1e-12 * (1.0 + out.dq[j].abs()));
            let want = ddq_s[j] * a * a + dq_s[j] * ad;
            prop_assert!((out.ddq[j] - want).abs() <= 1e-12 * (1.0 + want.abs()));
        }
        if let Some(p) = prev {
            let dt = t - t_prev;
            let ds = tick.s - p.s;
            if back == 0.0 {
                prop_assert!(ds >= 0.0, "s went back {} → {} (back = 0)", p.s, tick.s);
            }
            if nearest.is_none() {
                // Position reference continuous at checks: |Δq_ref| ≤ |θ'|max·|Δs| ≤ |θ'|max·max_rate·dt,
                // which goes to 0 with the tick.
                prop_assert!(ds <= cfg.max_rate * dt * (1.0 + 1e-9) + 1e-12, "s jumped by {} in {}", ds, dt);
                let dq = out.q.iter().zip(&prev_out.q).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                prop_assert!(dq <= lip * cfg.max_rate * dt + 1e-12, "q_ref jumped by {} in dt = {}", dq, dt);
            } else if back == 0.0 && !tick.checked {
                prop_assert!(ds <= cfg.max_rate * dt * (1.0 + 1e-9) + 1e-12);
            }
        }
        if t >= bound && back == 0.0 {
            prop_assert_eq!(tick.status, Status::Finished, "not finished by T_orig/min_rate");
        }
        if tick.status == Status::Finished && t >= bound {
            return Ok(());
        }
        if tick.status == Status::Finished && nearest.is_some() && back == 0.0 {
            return Ok(());
        }
        prev = Some(tick);
        prev_out.clone_from(&out);
        t_prev = t;
        t += steps[i % steps.len()];
        if back > 0.0 && t > bound * 4.0 + 10.0 {
            // With back > 0 the robot may pull the reference back forever; the invariants above
            // (finite, in range) are what is claimed.
            return Ok(());
        }
    }
    prop_assert!(false, "runaway");
    Ok(())
}

proptest! {
    #![proptest_config(proptest_config())]

    /// Without nearest: q_ref continuous, eqs. 13-15 hold, outputs finite, finished by the bound.
    #[test]
    fn tracking_reference_invariants(
        path in spline_strategy(),
        cfg in scaler_config(),
        robots in prop::collection::vec(robot(), 1..20),
        steps in prop::collection::vec(1e-3f64..2e-2, 1..10),
    ) {
        let cfg = ScalerConfig { min_rate: cfg.min_rate.max(0.2), ..cfg };
        run_tracking(path, cfg, None, &robots, &steps)?;
    }

    /// Nearest-point modification with back = 0: s non-decreasing (it may jump forward), in
    /// range, finished by T_orig/min_rate, outputs finite.
    #[test]
    fn nearest_with_back_zero_never_goes_back(
        path in spline_strategy(),
        cfg in scaler_config(),
        ahead in prop_oneof![Just(f64::INFINITY), 0.0f64..3.0],
        samples in 2usize..400,
        robots in prop::collection::vec(robot(), 1..20),
        steps in prop::collection::vec(1e-3f64..5e-2, 1..10),
    ) {
        let cfg = ScalerConfig { min_rate: cfg.min_rate.max(0.2), ..cfg };
        run_tracking(path, cfg, Some(NearestConfig { back: 0.0, ahead, samples }), &robots, &steps)?;
    }

    /// With back > 0 the reference may step back, but everything stays finite and in range.
    #[test]
    fn nearest_with_back_stays_finite(
        path in spline_strategy(),
        cfg in scaler_config(),
        back in 0.01f64..2.0,
        samples in 2usize..400,
        robots in prop::collection::vec(robot(), 1..20),
        steps in prop::collection::vec(1e-3f64..5e-2, 1..10),
    ) {
        let cfg = ScalerConfig { min_rate: cfg.min_rate.max(0.2), ..cfg };
        run_tracking(path, cfg, Some(NearestConfig { back, ahead: f64::INFINITY, samples }), &robots, &steps)?;
    }

    /// The grid's tree search equals a brute-force scan over the same index window.
    #[test]
    fn nearest_grid_matches_brute_force(
        dim in 1usize..5,
        count in 2usize..300,
        seed_points in prop::collection::vec(-1.0f64..1.0, 1200),
        queries in prop::collection::vec((prop::collection::vec(-1.5f64..1.5, 4), 0.0f64..1.0, 0.0f64..1.0), 1..20),
    ) {
        let pts: Vec<f64> = (0..count * dim).map(|i| seed_points[i % seed_points.len()] * (1.0 + (i / seed_points.len()) as f64)).collect();
        let duration = 3.0;
        let step = duration / (count - 1) as f64;
        let grid = NearestGrid::build(duration, count, dim, |s, out| {
            let i = (s / step).round() as usize;
            out.copy_from_slice(&pts[i * dim..(i + 1) * dim]);
        }).unwrap();
        for (x, u, v) in queries {
            let x = &x[..dim];
            let (a, b) = ((u * (count - 1) as f64) as usize, (v * (count - 1) as f64) as usize);
            let (lo, hi) = (a.min(b), a.max(b));
            let (i, d2) = grid.nearest_index(x, lo, hi);
            let brute = (lo..=hi)
                .map(|k| pts[k * dim..(k + 1) * dim].iter().zip(x).map(|(p, q)| (p - q) * (p - q)).sum::<f64>())
                .fold(f64::INFINITY, f64::min);
            prop_assert!(i >= lo && i <= hi, "index {} outside [{}, {}]", i, lo, hi);
            prop_assert_eq!(d2, brute);
            let di: f64 = pts[i * dim..(i + 1) * dim].iter().zip(x).map(|(p, q)| (p - q) * (p - q)).sum();
            prop_assert_eq!(di, d2);
        }
    }
}
