//! The robot's joint position limits against what a scenario asks of it: every sample of the path
//! (waypoints, CSV rows, inverse-kinematics samples) and the start. Beyond them is refused unless
//! `path.allow_beyond_limits = true`.

use trajscale::{Path, PiecewisePath};

use crate::build::Robot;
use crate::error::{KeyError, KeyResult};
use crate::schema::PathSpec;

/// Slack [rad or m] for values written at a limit and rounded on the way (a spline's knot).
const SLACK: f64 = 1e-9;

/// The first joint of `q` outside `[lower, upper]`: `(joint, value, lower, upper)`.
fn outside(q: &[f64], lower: &[f64], upper: &[f64]) -> Option<(usize, f64, f64, f64)> {
    (0..q.len())
        .find(|&j| !(q[j] >= lower[j] - SLACK && q[j] <= upper[j] + SLACK))
        .map(|j| (j, q[j], lower[j], upper[j]))
}

fn describe(robot: &Robot, (j, v, lo, hi): (usize, f64, f64, f64)) -> String {
    let name = robot.joint_name(j).map_or(String::new(), |n| format!(" ({n})"));
    format!("joint {j}{name} at {v} is beyond its limits [{lo}, {hi}]; set path.allow_beyond_limits = true to run it anyway")
}

/// Checks every knot of the built `path` (its waypoints, rows or samples) against the limits.
pub(crate) fn check_path(spec: &PathSpec, robot: &Robot, path: &PiecewisePath) -> KeyResult<()> {
    let Some((lower, upper)) = robot.position_limits().filter(|_| !spec.allow_beyond_limits) else {
        return Ok(());
    };
    let n = robot.dof;
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (k, s) in path.knots().iter().enumerate() {
        path.eval(*s, &mut q, &mut dq, &mut ddq);
        if let Some(bad) = outside(&q, lower, upper) {
            let key = match (&spec.waypoints, &spec.csv) {
                (Some(_), _) => format!("path.waypoints.points[{k}][{}]", bad.0),
                (None, Some(_)) => "path.csv.file".to_string(),
                _ => "path.cartesian".to_string(),
            };
            let what = match (&spec.waypoints, &spec.csv) {
                (Some(_), _) => String::new(),
                (None, Some(_)) => format!("data row {}: ", k + 1),
                _ => format!("sample {k} (t = {s:.4} s): "),
            };
            return Err(KeyError::new(key, format!("{what}{}", describe(robot, bad))));
        }
    }
    Ok(())
}

/// Checks the start `q0` (`sim.start`) against the limits.
pub(crate) fn check_start(spec: &PathSpec, robot: &Robot, q0: &[f64]) -> KeyResult<()> {
    let Some((lower, upper)) = robot.position_limits().filter(|_| !spec.allow_beyond_limits) else {
        return Ok(());
    };
    match outside(q0, lower, upper) {
        Some(bad) => Err(KeyError::new(format!("sim.start[{}]", bad.0), describe(robot, bad))),
        None => Ok(()),
    }
}
