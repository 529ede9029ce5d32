//! The speed-aware policy against references it does not compute itself: an error generated from
//! known coefficients (the fit must find them, the rate must meet the target by the quadratic's
//! root), a static error that no rate removes, exact resumption, and the rate limits.

use trajscale::{
    Boundary, ErrorMetric, JointSpace, Measurement, Path, PathSpeed, PiecewisePath, Policy, RateLimits, RateMode,
    Reference, ScalerConfig, SpeedAware, TimeScaler, TrackingScaler,
};

const DT: f64 = 1e-3;

fn policy(target: f64, speed_error: f64) -> Policy {
    Policy::SpeedAware(SpeedAware { target, speed_error, memory: 1.0 })
}

fn scaler(policy: Policy, duration: f64) -> TimeScaler {
    let cfg = ScalerConfig { min_rate: 0.05, max_rate: 4.0, ..ScalerConfig::new(duration, 0.05, policy) };
    TimeScaler::new(cfg).unwrap()
}

/// A path speed that varies along `s` (so the fit can separate speed from the intercept).
fn speed_at(s: f64) -> PathSpeed {
    PathSpeed { velocity: 1.0 + 0.8 * (1.3 * s).sin(), acceleration: 2.0 + 1.5 * (0.7 * s).cos() }
}

/// The error a plant with coefficients `[e0, k1, k2]` shows at `s` and rate `rate`.
fn generated(k: [f64; 3], s: f64, rate: f64) -> f64 {
    let p = speed_at(s);
    k[0] + k[1] * p.velocity * rate + k[2] * p.acceleration * rate * rate
}

/// Steps to the next check (clock time from `t`); returns the time after it.
fn to_next_check(sc: &mut TimeScaler, k: [f64; 3], mut t: f64) -> f64 {
    loop {
        let rate = sc.rate();
        let tick = sc.update_along(t, |s| (Measurement::error(generated(k, s, rate)), speed_at(s)));
        t += DT;
        if tick.checked {
            return t;
        }
    }
}

/// Runs a scaler against a generated error for `seconds` of clock time at 1 kHz, the error read at
/// the rate the scaler ran before the check (as a plant would show it).
fn drive(sc: &mut TimeScaler, k: [f64; 3], from: f64, seconds: f64) -> f64 {
    let mut t = from;
    while t < from + seconds && !sc.finished() {
        let rate = sc.rate();
        sc.update_along(t, |s| (Measurement::error(generated(k, s, rate)), speed_at(s)));
        t += DT;
    }
    t
}

#[test]
fn the_fit_finds_the_coefficients_that_generated_the_error() {
    let k = [1.5, 2.0, 0.3];
    let mut sc = scaler(policy(4.0, 0.5), 100.0);
    drive(&mut sc, k, 0.0, 30.0);
    let e = sc.estimate().unwrap();
    assert!((e.static_error - k[0]).abs() < 1e-5, "{e:?}");
    assert!((e.speed_gain - k[1]).abs() < 1e-5, "{e:?}");
    assert!((e.accel_gain - k[2]).abs() < 1e-5, "{e:?}");
}

#[test]
fn the_rate_puts_the_predicted_error_on_target() {
    // After convergence the rate a solves e0 + k1·v·a + k2·w·a² = target at the check's s.
    let (k, target) = ([1.5, 2.0, 0.3], 4.0);
    let mut sc = scaler(policy(target, 0.5), 100.0);
    let t = drive(&mut sc, k, 0.0, 30.0);
    to_next_check(&mut sc, k, t);
    let p = speed_at(sc.s());
    let (a, b, c) = (k[2] * p.acceleration, k[1] * p.velocity, k[0] - target);
    let root = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    assert!((sc.rate() - root).abs() < 1e-5, "rate {} vs the root {root}", sc.rate());
    assert!((generated(k, sc.s(), sc.rate()) - target).abs() < 1e-5);
}

#[test]
fn a_static_error_above_the_target_does_not_slow_the_motion_down_to_min_rate() {
    // e0 = 12 > target = 5: the budget is speed_error = 1, so k1·v·a = 1.
    let k = [12.0, 2.0, 0.0];
    let mut sc = scaler(policy(5.0, 1.0), 1000.0);
    let t = drive(&mut sc, k, 0.0, 30.0);
    to_next_check(&mut sc, k, t);
    let e = sc.estimate().unwrap();
    assert!((e.budget - 1.0).abs() < 1e-6, "{e:?}");
    let expected = 1.0 / (k[1] * speed_at(sc.s()).velocity);
    assert!(sc.rate() > 0.25 && (sc.rate() - expected).abs() < 1e-3 * expected, "{} vs {expected}", sc.rate());
    // The paper's policy with e2 = 10 sees e ≥ 12 at every check: min_rate.
    let mut paper = scaler(Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 }, 1000.0);
    drive(&mut paper, k, 0.0, 30.0);
    assert_eq!(paper.rate(), 0.05);
}

#[test]
fn an_error_that_does_not_depend_on_speed_lets_the_motion_run_at_max_rate() {
    let mut sc = scaler(policy(5.0, 1.0), 1000.0);
    drive(&mut sc, [3.0, 0.0, 0.0], 0.0, 20.0);
    assert_eq!(sc.rate(), 4.0);
    assert!(sc.estimate().unwrap().speed_gain < 1e-6);
}

#[test]
fn a_failed_sensor_gives_the_slowest_rate_and_never_a_nan() {
    let mut sc = scaler(policy(5.0, 1.0), 10.0);
    drive(&mut sc, [1.0, 1.0, 0.0], 0.0, 2.0);
    let before = sc.state().speed_fit.unwrap();
    let mut t = 2.0;
    loop {
        let tick = sc.update_along(t, |s| (Measurement::error(f64::NAN), speed_at(s)));
        t += DT;
        if tick.checked {
            break;
        }
    }
    assert_eq!(sc.rate(), 0.05);
    let after = sc.state().speed_fit.unwrap();
    assert_eq!((after.gains, after.covariance), (before.gains, before.covariance), "a NaN must not enter the fit");
    let mut sc = scaler(policy(5.0, 1.0), 10.0);
    for i in 0..5000 {
        let e = [f64::INFINITY, -3.0, 0.0, 1e300][i % 4];
        let speed = PathSpeed { velocity: [f64::NAN, 1e300, 0.0, 2.0][i % 4], acceleration: f64::INFINITY };
        let tick = sc.update_along(i as f64 * DT, |_| (Measurement::error(e), speed));
        assert!(tick.rate.is_finite() && tick.s.is_finite());
    }
}

#[test]
fn a_resumed_scaler_continues_bit_for_bit() {
    let k = [1.0, 1.5, 0.2];
    let mut a = scaler(policy(3.0, 0.5), 60.0);
    let t = drive(&mut a, k, 0.0, 3.0);
    let mut b = TimeScaler::from_state(*a.config(), a.state()).unwrap();
    drive(&mut a, k, t, 5.0);
    drive(&mut b, k, t, 5.0);
    assert_eq!(a.state(), b.state());
    assert_eq!(a.estimate(), b.estimate());
    // A fit given to another policy is refused by name.
    let semi = ScalerConfig::new(60.0, 0.05, Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 });
    assert_eq!(TimeScaler::from_state(semi, a.state()).unwrap_err().field(), "speed_fit");
}

#[test]
fn the_parameters_are_checked_by_name() {
    for (p, field) in [
        (SpeedAware { target: 0.0, speed_error: 1.0, memory: 1.0 }, "target"),
        (SpeedAware { target: 1.0, speed_error: f64::NAN, memory: 1.0 }, "speed_error"),
        (SpeedAware { target: 1.0, speed_error: 1.0, memory: -1.0 }, "memory"),
    ] {
        let err = TimeScaler::new(ScalerConfig::new(1.0, 0.05, Policy::SpeedAware(p))).unwrap_err();
        assert_eq!(err.field(), field);
    }
}

/// A tracker on a 2-joint spline whose measured joints lag the reference by 0.1 s of its velocity
/// (an error that grows with speed) plus a constant offset (one that does not); the rates.
fn tracked_run(governed: bool) -> (Vec<f64>, Vec<f64>) {
    let times = [0.0, 1.0, 2.0, 3.0, 4.0];
    let points = [0.0, 0.0, 0.5, -0.3, 1.0, 0.2, 0.4, 0.6, 0.0, 0.0];
    let path = PiecewisePath::spline(&times, &points, 2, Boundary::Clamped).unwrap();
    let cfg = ScalerConfig { max_rate: 2.0, ..ScalerConfig::new(path.duration(), 0.05, policy(2.0, 0.5)) };
    let sc = if governed {
        TimeScaler::new(ScalerConfig {
            rate: RateMode::Governed(RateLimits { rate_accel: 1.0, rate_jerk: 10.0 }),
            ..cfg
        })
        .unwrap()
    } else {
        TimeScaler::new(cfg).unwrap()
    };
    let metric = ErrorMetric::new(JointSpace { dof: 2 }, 1.0).unwrap();
    let mut tr = TrackingScaler::new(path, sc, metric, None).unwrap();
    let mut out = Reference::new(2);
    let (mut rates, mut ts) = (vec![], vec![]);
    let mut q = [0.0; 2];
    for i in 0..40_000 {
        let t = i as f64 * DT;
        // Measured: 0.1 s behind the reference's velocity, plus a 1 mrad offset.
        for j in 0..2 {
            q[j] = out.q[j] - 0.1 * out.dq[j] + 0.001;
        }
        let tick = tr.update(t, &q, &mut out).unwrap();
        rates.push(tick.rate);
        ts.push(t);
        if tr.scaler().finished() {
            break;
        }
    }
    assert!(tr.scaler().finished());
    (ts, rates)
}

#[test]
fn under_rate_limits_the_rate_keeps_its_acceleration_bound() {
    let (_, rates) = tracked_run(true);
    for w in rates.windows(2) {
        assert!((w[1] - w[0]).abs() <= 1.0 * DT * (1.0 + 1e-9) + 1e-12, "{} -> {}", w[0], w[1]);
    }
    let (_, free) = tracked_run(false);
    assert!(free.iter().all(|r| (0.0..=2.0).contains(r)));
}
