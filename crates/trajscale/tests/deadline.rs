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

    // Open: the governed rate's arrival estimate reports `late` where the motion is on time.
    #[test]
    #[ignore = "the governed deadline is not yet validated (docs/algorithm.md, A deadline)"]
    fn the_governed_rate_ends_by_the_deadline_below_its_caps(
        duration in 1.0f64..4.0,
        margin in 1.5f64..4.0,
        errors in prop::collection::vec(prop_oneof![Just(0.0), Just(50.0)], 1..20),
        cap in 1.2f64..3.0,
    ) {
        let limits = RateLimits { rate_accel: 4.0, rate_jerk: 40.0 };
        let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.5 };
        // Ramping from rest to the cap and braking at the end cost about cap / accel + accel / jerk each.
        let slack = 2.0 * (cap / limits.rate_accel + limits.rate_accel / limits.rate_jerk);
        let deadline = margin * duration / cap + slack;
        let cfg = ScalerConfig {
            max_rate: 4.0,
            rate: RateMode::Governed(limits),
            max_duration: Some(deadline),
            ..ScalerConfig::new(duration, 0.05, policy)
        };
        let mut scaler = TimeScaler::new(cfg).unwrap();
        let caps = SpeedCaps::from_cells(duration, vec![cap; 50]).unwrap();
        scaler.set_caps(&caps).unwrap();
        let done = finish(&mut scaler, &errors, |t, sc| {
            assert!(sc.rate() <= cap * (1.0 + 1e-9), "rate {} above the cap {cap} at t = {t}", sc.rate());
            assert!(!sc.progress().late, "late at t = {t}");
        });
        let done = done.expect("the motion finishes");
        prop_assert!(done <= deadline + DT + 1e-9, "finished at {done} s, deadline {deadline} s");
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
#[ignore = "the governed deadline is not yet validated (docs/algorithm.md, A deadline)"]
fn a_deadline_the_override_or_caps_make_impossible_is_reported_late() {
    let limits = RateLimits { rate_accel: 4.0, rate_jerk: 40.0 };
    let cfg = ScalerConfig {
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
