//! The deadline `max_duration`: over random paths' durations, policies, modes, rate modes and
//! error sequences, the motion ends by the deadline plus one tick whenever the rate limits allow
//! it, the rate stays in its bounds, `progress()` bounds the time left by the deadline, and an
//! impossible deadline is refused at construction or reported by `progress().late`.

use proptest::prelude::*;
use trajscale::{Mode, Policy, RateLimits, RateMode, ScalerConfig, SpeedCaps, Status, TimeScaler};

const DT: f64 = 1e-3;

fn config() -> impl Strategy<Value = ScalerConfig> {
    (
        0.5f64..4.0,
        0.01f64..0.4,
        (0.2f64..1.0, 1.0f64..1.5),
        prop_oneof![Just(Mode::Total), Just(Mode::Remaining), Just(Mode::Absolute)],
        any::<bool>(),
        (0.05f64..1.0, 1.0f64..4.0),
        prop_oneof![Just(None), (0.5f64..20.0).prop_map(Some)],
        1.05f64..4.0,
    )
        .prop_map(
            |(duration, t_check, (slowdown, speedup), mode, initial_check, (min_rate, max_rate), slew, margin)| {
                let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup, slowdown };
                ScalerConfig {
                    mode,
                    initial_check,
                    min_rate,
                    max_rate,
                    rate: RateMode::from_keys(slew, None, None).unwrap(),
                    // At max_rate the motion would take duration / max_rate: the deadline leaves room.
                    max_duration: Some(margin * duration / max_rate),
                    ..ScalerConfig::new(duration, t_check, policy)
                }
            },
        )
}

/// Runs the scaler on `errors` (cycled) until it finishes; returns the finish time [s].
fn finish(scaler: &mut TimeScaler, errors: &[f64], check: impl Fn(f64, &TimeScaler)) -> Option<f64> {
    let cfg = *scaler.config();
    let end = 2.0 * cfg.duration / cfg.min_rate + 10.0;
    let mut k = 0usize;
    loop {
        let t = k as f64 * DT;
        if t > end {
            return None;
        }
        let tick = scaler.update(t, errors[k % errors.len()]);
        if tick.status == Status::Finished {
            return Some(t);
        }
        check(t, scaler);
        k += 1;
    }
}

proptest! {
    #[test]
    fn the_motion_ends_by_the_deadline_within_the_rate_bounds(
        cfg in config(),
        errors in prop::collection::vec(prop_oneof![Just(0.0), Just(5.0), Just(50.0), Just(f64::NAN)], 1..40),
    ) {
        let deadline = cfg.max_duration.unwrap();
        let mut scaler = TimeScaler::new(cfg).unwrap();
        let bounds = std::cell::RefCell::new(Vec::new());
        let done = finish(&mut scaler, &errors, |t, sc| {
            let rate = sc.rate();
            assert!(rate >= cfg.min_rate * (1.0 - 1e-12) && rate <= cfg.max_rate * (1.0 + 1e-12), "rate {rate} at t = {t}");
            let p = sc.progress();
            assert!(!p.late, "late at t = {t} although the deadline is feasible");
            bounds.borrow_mut().push((t, p.remaining_bound));
        });
        let done = done.expect("the motion finishes");
        prop_assert!(done <= deadline + DT + 1e-9, "finished at {done} s, deadline {deadline} s");
        for (t, bound) in bounds.into_inner() {
            prop_assert!(done - t <= bound + DT + 1e-9, "at t = {t}: {} s left, bound {bound} s", done - t);
        }
    }

    #[test]
    fn the_governed_rate_ends_by_the_deadline_below_its_caps(
        su in governed(),
        margin in 1.0f64..3.0,
        errors in prop::collection::vec(prop_oneof![Just(0.0), Just(5.0), Just(50.0), Just(f64::NAN)], 1..20),
    ) {
        // Reaching the speed v and stopping from it take at most v/accel + accel/jerk each, and
        // the rest at v at most T_orig/v: a deadline above that is feasible (margin ≥ 1).
        let v = su.top_speed();
        let l = su.limits;
        let deadline = margin * su.duration / v + 2.0 * (v / l.rate_accel + l.rate_accel / l.rate_jerk);
        let (mut scaler, cfg) = su.scaler(deadline);
        let run = run_governed(&mut scaler, &errors, &[]);
        run.check_bounds(&cfg, v);
        prop_assert!(run.late_at.is_none(), "late at t = {:?} although the deadline is feasible", run.late_at);
        let done = run.done.expect("the motion finishes");
        prop_assert!(done <= deadline + DT + 1e-9, "finished at {done} s, deadline {deadline} s");
        for (t, bound) in run.bounds {
            prop_assert!(done - t <= bound + DT + 1e-9, "at t = {t}: {} s left, bound {bound} s", done - t);
        }
    }

    /// Under overrides lowered and raised at random ticks and deadlines often too short: a late
    /// report is never a false alarm (the motion then ends after the deadline unless the override
    /// rises again), and a motion that ends late was reported late before it ended.
    #[test]
    fn a_missed_governed_deadline_is_reported_and_a_late_report_is_true(
        su in governed(),
        margin in 0.5f64..2.0,
        errors in prop::collection::vec(prop_oneof![Just(0.0), Just(50.0)], 1..20),
        changes in prop::collection::vec((0.0f64..1.0, 0.2f64..1.0), 0..4),
    ) {
        let deadline = (margin * su.duration / su.top_speed()).max(su.duration / su.max_rate);
        let (mut scaler, cfg) = su.scaler(deadline);
        let end = 2.0 * su.duration / su.top_speed();
        let mut changes: Vec<(f64, f64)> = changes.iter().map(|&(at, f)| (at * end, f)).collect();
        changes.sort_by(|a, b| a.0.total_cmp(&b.0));
        let run = run_governed(&mut scaler, &errors, &changes);
        run.check_bounds(&cfg, su.cap.map_or(su.max_rate, |c| c.min(su.max_rate)));
        let done = run.done.expect("the motion finishes");
        if done > deadline + DT + 1e-9 {
            prop_assert!(run.late_at.is_some(), "finished at {done} s after the deadline {deadline} s, never late");
        }
        // The override before each change, to see whether a change raised it.
        let before: Vec<f64> = std::iter::once(su.speed_override).chain(changes.iter().map(|c| c.1)).collect();
        for &t in &run.late_ticks {
            let raised = changes.iter().zip(&before).any(|(&(at, f), &old)| at > t && f > old);
            if !raised {
                prop_assert!(done > deadline - 1e-6, "late at t = {t}, yet finished at {done} s by {deadline} s");
            }
        }
    }
}

/// A governed setup: the path's duration, the rate limits, `max_rate`, a constant override, and
/// uniform caps or none.
#[derive(Debug, Clone)]
struct Governed {
    duration: f64,
    limits: RateLimits,
    max_rate: f64,
    mode: Mode,
    slowdown: f64,
    speed_override: f64,
    cap: Option<f64>,
}

fn governed() -> impl Strategy<Value = Governed> {
    (
        0.3f64..4.0,
        (0.5f64..8.0, 5.0f64..100.0),
        1.0f64..4.0,
        prop_oneof![Just(Mode::Total), Just(Mode::Remaining), Just(Mode::Absolute)],
        0.2f64..1.0,
        prop_oneof![Just(1.0), 0.3f64..1.0],
        prop_oneof![Just(None), (0.3f64..3.0).prop_map(Some)],
    )
        .prop_map(|(duration, (accel, jerk), max_rate, mode, slowdown, speed_override, cap)| Governed {
            duration,
            limits: RateLimits { rate_accel: accel, rate_jerk: jerk },
            max_rate,
            mode,
            slowdown,
            speed_override,
            cap,
        })
}

impl Governed {
    /// The fastest rate the setup allows [1]: `max_rate` times the override, below the cap.
    fn top_speed(&self) -> f64 {
        let v = self.max_rate * self.speed_override;
        self.cap.map_or(v, |c| v.min(c))
    }

    fn scaler(&self, deadline: f64) -> (TimeScaler, ScalerConfig) {
        let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: self.slowdown };
        let cfg = ScalerConfig {
            mode: self.mode,
            max_rate: self.max_rate,
            rate: RateMode::Governed(self.limits),
            max_duration: Some(deadline),
            ..ScalerConfig::new(self.duration, 0.05, policy)
        };
        let mut scaler = TimeScaler::new(cfg).unwrap();
        scaler.set_override(self.speed_override).unwrap();
        if let Some(cap) = self.cap {
            scaler.set_caps(&SpeedCaps::from_cells(self.duration, vec![cap; 50]).unwrap()).unwrap();
        }
        (scaler, cfg)
    }
}

/// What a governed run showed, tick by tick.
struct GovernedRun {
    done: Option<f64>,
    /// The first tick (before the finish) at which `progress().late` was set.
    late_at: Option<f64>,
    late_ticks: Vec<f64>,
    /// `(t, progress().remaining_bound)` while running at override 1.
    bounds: Vec<(f64, f64)>,
    /// `(rate, rate_dot)` per tick.
    rates: Vec<(f64, f64)>,
}

impl GovernedRun {
    /// The rate stays in `[0, top]`, `|s̈| ≤ rate_accel`, and `s̈` changes by at most
    /// `rate_jerk · dt` a tick.
    fn check_bounds(&self, cfg: &ScalerConfig, top: f64) {
        let l = cfg.rate.limits().unwrap();
        for (k, &(rate, rate_dot)) in self.rates.iter().enumerate() {
            assert!((0.0..=top * (1.0 + 1e-9)).contains(&rate), "rate {rate} at tick {k}, top {top}");
            assert!(rate_dot.abs() <= l.rate_accel * (1.0 + 1e-9), "rate_dot {rate_dot} at tick {k}");
            if k > 0 {
                let jump = (rate_dot - self.rates[k - 1].1).abs();
                assert!(jump <= l.rate_jerk * DT * (1.0 + 1e-9) + 1e-12, "rate_dot jumps by {jump} at tick {k}");
            }
        }
    }
}

/// Runs a governed scaler on `errors` (cycled), setting the override at the `(t, factor)` changes.
fn run_governed(scaler: &mut TimeScaler, errors: &[f64], changes: &[(f64, f64)]) -> GovernedRun {
    let end = 2.0 * scaler.config().duration / scaler.config().min_rate + 10.0;
    let mut run = GovernedRun { done: None, late_at: None, late_ticks: vec![], bounds: vec![], rates: vec![] };
    let mut next = 0;
    let mut k = 0usize;
    loop {
        let t = k as f64 * DT;
        if t > end {
            return run;
        }
        while next < changes.len() && changes[next].0 <= t {
            scaler.set_override(changes[next].1).unwrap();
            next += 1;
        }
        let tick = scaler.update(t, errors[k % errors.len()]);
        run.rates.push((tick.rate, tick.rate_dot));
        if tick.status == Status::Finished {
            run.done = Some(t);
            return run;
        }
        let p = scaler.progress();
        if p.late {
            run.late_at.get_or_insert(t);
            run.late_ticks.push(t);
        }
        if next == 0 {
            run.bounds.push((t, p.remaining_bound));
        }
        k += 1;
    }
}

#[test]
fn a_deadline_shorter_than_the_fastest_motion_is_refused() {
    let policy = Policy::semi_constant();
    let cfg = ScalerConfig { max_rate: 2.0, max_duration: Some(0.9), ..ScalerConfig::new(2.0, 0.1, policy) };
    assert_eq!(TimeScaler::new(cfg).unwrap_err().field(), "max_duration");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let cfg = ScalerConfig { max_duration: Some(bad), ..cfg };
        assert_eq!(TimeScaler::new(cfg).unwrap_err().field(), "max_duration");
    }
}

#[test]
fn a_deadline_the_override_or_caps_make_impossible_is_reported_late() {
    let limits = RateLimits { rate_accel: 4.0, rate_jerk: 40.0 };
    let cfg = ScalerConfig {
        max_rate: 1.0,
        rate: RateMode::Governed(limits),
        max_duration: Some(2.5),
        ..ScalerConfig::new(2.0, 0.05, Policy::semi_constant())
    };
    let mut scaler = TimeScaler::new(cfg).unwrap();
    scaler.update(0.0, 0.0);
    assert!(!scaler.progress().late);
    scaler.set_override(0.5).unwrap(); // at most half speed: 2 s of path take >= 4 s
    assert!(scaler.progress().late);
    scaler.set_override(1.0).unwrap();
    scaler.set_caps(&SpeedCaps::from_cells(2.0, vec![0.5; 10]).unwrap()).unwrap();
    assert!(scaler.progress().late);
    // Without a deadline nothing is late.
    let free = TimeScaler::new(ScalerConfig { max_duration: None, ..cfg }).unwrap();
    assert!(!free.progress().late);
}

#[test]
fn without_errors_above_the_band_the_deadline_changes_nothing() {
    // A deadline the nominal motion meets leaves the paper's map as it is.
    let cfg = ScalerConfig { initial_check: true, ..ScalerConfig::new(2.0, 0.05, Policy::semi_constant()) };
    let (mut free, mut timed) =
        (TimeScaler::new(cfg).unwrap(), TimeScaler::new(ScalerConfig { max_duration: Some(3.0), ..cfg }).unwrap());
    for k in 0..2500 {
        let t = k as f64 * DT;
        assert_eq!(free.update(t, 5.0), timed.update(t, 5.0));
    }
}
