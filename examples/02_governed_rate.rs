//! 02: the governed rate. 01's motion, with a rate acceleration and jerk bound, so that the
//! reference stays smooth when the rate changes; an operator override of 0.8, joint-velocity caps
//! that are never exceeded, and a pause from 1.0 s to 1.5 s that comes to rest on the path and
//! resumes (docs/smooth-scaling.md). Mirrored in 02_governed_rate.{py,c}.
//! Run: `cargo run --release -p trajscale --example 02_governed_rate`.

use trajscale::{Boundary, ErrorMetric, Governed, JointSpace, PiecewisePath, Policy, RateLimits, RateMode};
use trajscale::{Reference, ScalerConfig, SpeedCaps, TimeScaler, TrackingScaler};

const CAP: f64 = 0.8; // joint velocity limit [rad/s]

fn main() -> Result<(), trajscale::Error> {
    let times = [0.0, 1.0, 2.0]; // [s]
    let points = [0.0, 0.0, 0.5, 1.0, 1.0, 0.0]; // 3 waypoints x 2 joints [rad]
    let path = PiecewisePath::spline(&times, &points, 2, Boundary::Clamped)?;
    let caps = SpeedCaps::joint_velocity(&path, &[CAP, CAP], 1000)?; // before the motion: it allocates
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };
    let rate = RateMode::Governed(RateLimits { rate_accel: 2.0, rate_jerk: 20.0 }); // |s̈| ≤ 2 /s, |s⃛| ≤ 20 /s²
    let scaler = TimeScaler::new(ScalerConfig { rate, ..ScalerConfig::new(2.0, 0.05, policy) })?;
    let mut tracking = TrackingScaler::new(path, scaler, ErrorMetric::new(JointSpace { dof: 2 }, 0.1)?, None)?;
    tracking.set_caps(&caps)?; // the governor's calls are the trait `Governed`
    tracking.set_override(0.8)?; // the operator's speed slider, in [0, 1]; may change at any time

    let (mut reference, mut q, mut dq_last) = (Reference::new(2), [0.0; 2], [0.0; 2]);
    let (mut fastest, mut largest_step, mut still, mut t) = (0.0f64, 0.0f64, 0.0, 0.0); // [rad/s], [rad/s per tick], [s]
    for k in 0..20_000 {
        t = k as f64 * 1e-3; // 1 kHz
        if k == 1000 {
            tracking.pause()?; // brakes along the jerk-limited profile and holds on the path
        }
        if k == 1500 {
            tracking.resume()?;
        }
        tracking.update(t, &q, &mut reference)?;
        for j in 0..2 {
            fastest = fastest.max(reference.dq[j].abs());
            largest_step = largest_step.max((reference.dq[j] - dq_last[j]).abs());
        }
        still += if tracking.scaler().rate() == 0.0 { 1e-3 } else { 0.0 };
        dq_last.copy_from_slice(&reference.dq);
        if tracking.scaler().finished() {
            break;
        }
        for j in 0..2 {
            q[j] += 0.05 * (reference.q[j] - q[j]); // fake plant: a lagging follower
        }
    }
    let travel = tracking.scaler().travel_time();
    println!(
        "finished after {t:.3} s (travel time {travel:.3} s), largest |dq_ref| {fastest:.3} rad/s (cap {CAP}), \
         largest dq_ref step {largest_step:.4} rad/s, at rest {still:.3} s"
    );
    std::process::exit(if tracking.scaler().finished() && fastest <= CAP + 1e-9 { 0 } else { 1 })
}
