//! The robot's joint position limits against what a scenario asks of it: every sample of the path
//! (waypoints, CSV rows, inverse-kinematics samples) and the start. Beyond them is refused unless
//! `path.allow_beyond_limits = true`.

use trajscale::{Path, PiecewisePath};

use crate::error::{KeyError, KeyResult};
use crate::schema::{shown, PathSpec};

/// Slack [rad or m] for values written at a limit and rounded on the way (a spline's knot).
const SLACK: f64 = 1e-9;

/// A URDF robot's joint position limits [rad or m] and joint names.
pub(crate) struct PositionLimits<'a> {
    pub lower: &'a [f64],
    pub upper: &'a [f64],
    pub names: &'a [String],
}

/// The first joint of `q` outside `[lower, upper]`: `(joint, value, lower, upper)`.
fn outside(q: &[f64], lower: &[f64], upper: &[f64]) -> Option<(usize, f64, f64, f64)> {
    (0..q.len())
        .find(|&j| !(q[j] >= lower[j] - SLACK && q[j] <= upper[j] + SLACK))
        .map(|j| (j, q[j], lower[j], upper[j]))
}

fn describe(limits: &PositionLimits, (j, v, lo, hi): (usize, f64, f64, f64)) -> String {
    let name = limits.names.get(j).map_or(String::new(), |n| format!(" ({n})"));
    let (v, lo, hi) = (shown(v), shown(lo), shown(hi));
    format!("joint {j}{name} at {v} is beyond its limits [{lo}, {hi}]; set path.allow_beyond_limits = true to run it anyway")
}

/// Checks every knot of the built `path` (its waypoints, rows or samples) against the limits.
pub(crate) fn check_path(spec: &PathSpec, limits: Option<PositionLimits>, path: &PiecewisePath) -> KeyResult<()> {
    let Some(limits) = limits.filter(|_| !spec.allow_beyond_limits) else {
        return Ok(());
    };
    let (lower, upper, n) = (limits.lower, limits.upper, limits.lower.len());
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
            return Err(KeyError::new(key, format!("{what}{}", describe(&limits, bad))));
        }
    }
    Ok(())
}

/// Checks the start `q0` (`sim.start`) against the limits.
pub(crate) fn check_start(spec: &PathSpec, limits: Option<PositionLimits>, q0: &[f64]) -> KeyResult<()> {
    let Some(limits) = limits.filter(|_| !spec.allow_beyond_limits) else {
        return Ok(());
    };
    match outside(q0, limits.lower, limits.upper) {
        Some(bad) => Err(KeyError::new(format!("sim.start[{}]", bad.0), describe(&limits, bad))),
        None => Ok(()),
    }
}
