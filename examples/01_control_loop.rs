//! 01: a control loop. A 2-joint spline through three waypoints, a fake plant that lags its
//! reference, and the time scaler slowing the motion down when the tracking error grows.
//! Mirrored in 01_control_loop.{py,c,cpp}: all four print the same line.
//! Run: `cargo run --release -p trajscale --example 01_control_loop`.

use trajscale::{Boundary, ErrorMetric, JointSpace, PiecewisePath, Policy, Reference, ScalerConfig, Status};
use trajscale::{TimeScaler, TrackingScaler};

fn main() -> Result<(), trajscale::Error> {
    let times = [0.0, 1.0, 2.0]; // [s]
    let points = [0.0, 0.0, 0.5, 1.0, 1.0, 0.0]; // 3 waypoints x 2 joints [rad]
    let path = PiecewisePath::spline(&times, &points, 2, Boundary::Clamped)?;
    let policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 }; // errors in %
    let scaler = TimeScaler::new(ScalerConfig::new(2.0, 0.05, policy))?; // 2 s nominal, a check every 50 ms
    let metric = ErrorMetric::new(JointSpace { dof: 2 }, 0.1)?; // % of 0.1 rad
    let mut tracking = TrackingScaler::new(path, scaler, metric, None)?;

    // Everything is allocated above; the loop allocates nothing.
    let (mut reference, mut q, mut t) = (Reference::new(2), [0.0; 2], 0.0);
    let status = loop {
        let tick = tracking.update(t, &q, &mut reference)?; // send reference.q, .dq, .ddq to your controller
        if tick.status != Status::Working {
            break tick.status;
        }
        for j in 0..2 {
            q[j] += 0.05 * (reference.q[j] - q[j]); // fake plant: a lagging follower
        }
        t += 0.001; // 1 kHz
    };
    if status != Status::Finished {
        eprintln!("stopped with {status:?}");
        std::process::exit(1);
    }
    let travel = tracking.scaler().travel_time();
    println!("finished after {t:.3} s (travel time {travel:.3} s, nominal 2 s), q = ({:.3}, {:.3})", q[0], q[1]);
    Ok(())
}
