//! The per-tick update allocates nothing (docs/conventions.md, convention 4). A counting global allocator
//! wraps `System`; only allocations made on the thread that armed the counter are counted, and
//! the file holds a single #[test], so the harness's own threads cannot pollute the count.

#[path = "common/alloc_counter.rs"]
mod alloc_counter;
use alloc_counter::allocations_in;

use trajscale::Governed;
use trajscale::{
    Boundary, ErrorMetric, JointSpace, Mode, NearestConfig, Path, PiecewisePath, Policy, RateLimits, RateMode,
    Reference, ScalerConfig, SpeedCaps, SpeedFactorUnit, TimeScaler, TrackingScaler,
};

fn spline(dof: usize, n: usize) -> PiecewisePath {
    let times: Vec<f64> = (0..n).map(|i| i as f64 * 0.5).collect();
    let points: Vec<f64> = (0..n * dof).map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.1).collect();
    PiecewisePath::spline(&times, &points, dof, Boundary::Clamped).unwrap()
}

fn tracker(
    dof: usize,
    nearest: Option<NearestConfig>,
    rate_slew: Option<f64>,
) -> TrackingScaler<PiecewisePath, JointSpace> {
    let path = spline(dof, 20);
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };
    let cfg = ScalerConfig {
        rate: RateMode::from_keys(rate_slew, None, None).unwrap(),
        initial_check: true,
        ..ScalerConfig::new(9.5, 0.01, policy)
    };
    let metric = ErrorMetric::new(JointSpace { dof }, 0.5).unwrap();
    TrackingScaler::new(path, TimeScaler::new(cfg).unwrap(), metric, nearest).unwrap()
}

/// Drives a tracker through `ticks` updates, measured q alternating near and far from the
/// reference (and NaN now and then), restarting when the motion finishes. Inputs are built
/// before the counter is armed.
fn drive(tr: &mut TrackingScaler<PiecewisePath, JointSpace>, dof: usize, ticks: usize) -> usize {
    let mut out = Reference::new(dof);
    let mut q = vec![0.0; dof];
    let nan = vec![f64::NAN; dof];
    let mut p = vec![0.0; dof];
    allocations_in(|| {
        let mut t = 0.0;
        for i in 0..ticks {
            for (qj, rj) in q.iter_mut().zip(&out.q) {
                *qj = rj + if (i / 500) % 2 == 0 { 0.001 } else { 0.2 };
            }
            let r = if i % 97 == 0 {
                tr.update(t, &nan, &mut out)
            } else if i % 13 == 0 {
                p.copy_from_slice(&q);
                tr.update_with_point(t, &p, &mut out)
            } else {
                tr.update(t, &q, &mut out)
            };
            let tick = r.unwrap();
            if i % 50 == 0 {
                // Measurement calls and a bad clock take the same path.
                let _ = tr.update(f64::NAN, &q, &mut out);
                let _ = tr.measure_point(tick.s, &q);
            }
            t += 0.001;
            if tr.scaler().finished() {
                tr.reset();
                t = 0.0;
            }
        }
    })
}

/// A governed tracker with joint velocity caps at 60 % of each joint's peak speed.
fn governed_tracker(dof: usize, mode: Mode) -> TrackingScaler<PiecewisePath, JointSpace> {
    let path = spline(dof, 20);
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.5, slowdown: 0.77 };
    let cfg = ScalerConfig { mode, initial_check: true, ..ScalerConfig::new(path.duration(), 0.01, policy) };
    let scaler = TimeScaler::new(ScalerConfig {
        rate: RateMode::Governed(RateLimits { rate_accel: 2.0, rate_jerk: 20.0 }),
        ..cfg
    })
    .unwrap();
    let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let mut peak = vec![1e-6f64; dof];
    for k in 0..=1000 {
        path.eval(path.duration() * k as f64 / 1000.0, &mut q, &mut dq, &mut ddq);
        for (p, v) in peak.iter_mut().zip(&dq) {
            *p = p.max(0.6 * v.abs());
        }
    }
    let caps = SpeedCaps::joint_velocity(&path, &peak, 500).unwrap();
    let metric = ErrorMetric::new(JointSpace { dof }, 0.5).unwrap();
    let mut tr = TrackingScaler::new(path, scaler, metric, None).unwrap();
    tr.set_caps(&caps).unwrap();
    tr
}

/// `drive`, with override changes, pauses, resumes, a stop now and then, progress and the speed
/// factor read every tick.
fn drive_governed(tr: &mut TrackingScaler<PiecewisePath, JointSpace>, dof: usize, ticks: usize) -> usize {
    let mut out = Reference::new(dof);
    let mut q = vec![0.0; dof];
    allocations_in(|| {
        let mut t = 0.0;
        for i in 0..ticks {
            for (qj, rj) in q.iter_mut().zip(&out.q) {
                *qj = rj + if (i / 500) % 2 == 0 { 0.001 } else { 0.2 };
            }
            std::hint::black_box(tr.update(t, &q, &mut out).unwrap());
            std::hint::black_box((tr.progress(), tr.speed_factor(SpeedFactorUnit::Percent)));
            match i % 3000 {
                300 => tr.set_override(0.3).unwrap(),
                900 => tr.pause().unwrap(),
                1500 => tr.resume().unwrap(),
                2000 => tr.set_override(1.0).unwrap(),
                _ => {}
            }
            if i % 20_000 == 19_999 {
                std::hint::black_box(tr.stop().unwrap());
            }
            t += 0.001;
            if tr.scaler().finished() || tr.progress().stopped && tr.scaler().rate() == 0.0 {
                tr.reset();
                t = 0.0;
            }
        }
    })
}

#[test]
fn updates_allocate_nothing() {
    // The counter works: a Vec made while armed is seen.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 64]))) >= 1);

    // TimeScaler, every mode and policy, with and without slew, errors including non-finite ones.
    for mode in [Mode::Total, Mode::Remaining, Mode::Absolute] {
        for slew in [None, Some(0.5)] {
            for policy in [
                Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 },
                Policy::Hyperbolic { e_ok: 2.0, min_factor: 0.2, max_factor: 3.0 },
            ] {
                let cfg = ScalerConfig {
                    mode,
                    rate: RateMode::from_keys(slew, None, None).unwrap(),
                    initial_check: true,
                    ..ScalerConfig::new(5.0, 0.01, policy)
                };
                let mut sc = TimeScaler::new(cfg).unwrap();
                let errors = [0.0, 0.3, 5.0, 50.0, f64::NAN, f64::INFINITY];
                let n = allocations_in(|| {
                    let mut t = 0.0;
                    for i in 0..200_000usize {
                        let tick = sc.update(t, errors[(i / 300) % errors.len()]);
                        std::hint::black_box(tick);
                        if i % 1000 == 0 {
                            std::hint::black_box(sc.update(t - 1.0, 0.0));
                        }
                        t += 0.001;
                        if sc.finished() {
                            sc.reset();
                            t = 0.0;
                        }
                    }
                });
                assert_eq!(n, 0, "TimeScaler::update allocated ({mode:?}, slew {slew:?}, {policy:?})");
            }
        }
    }

    // TrackingScaler on a 20-waypoint spline: 7 joints and 2 joints, without and with nearest.
    for dof in [7, 2] {
        for slew in [None, Some(1.0)] {
            let mut tr = tracker(dof, None, slew);
            assert_eq!(
                drive(&mut tr, dof, 100_000),
                0,
                "TrackingScaler::update allocated ({dof} joints, slew {slew:?})"
            );
            let nearest = NearestConfig { back: 0.2, ahead: 2.0, samples: 2000 };
            let mut tr = tracker(dof, Some(nearest), slew);
            assert_eq!(drive(&mut tr, dof, 100_000), 0, "TrackingScaler::update with nearest allocated ({dof} joints)");
            let mut tr = tracker(dof, Some(NearestConfig::default()), slew);
            assert_eq!(drive(&mut tr, dof, 50_000), 0, "nearest with the default window allocated ({dof} joints)");
        }
    }

    // The governed tick (rate limits, caps, override, pause / resume / stop, progress), 7 and 2
    // joints, every mode.
    for dof in [7, 2] {
        for mode in [Mode::Total, Mode::Remaining, Mode::Absolute] {
            let mut tr = governed_tracker(dof, mode);
            assert_eq!(drive_governed(&mut tr, dof, 100_000), 0, "governed update allocated ({dof} joints, {mode:?})");
        }
    }
}
