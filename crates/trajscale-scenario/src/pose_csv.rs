//! A sampled tool path of poses from a CSV file: rows `t, x, y, z, qx, qy, qz, qw` [s, m,
//! quaternion], as CAD/CAM tools and MoveIt's Cartesian requests give them. Errors name the row.

use std::path::Path;

use trajscale::robot::multibody::CartesianSamples;

use crate::csv::{timed_rows, Rows};
use crate::files::{read_text, MAX_CSV_BYTES};

/// Columns of a row: the time, the position, the quaternion.
const COLUMNS: usize = 8;

/// Reads the poses, their times shifted to start at 0 and scaled to end at `duration` [s].
/// `Err` is `(row or 0 for the file, message)`.
pub(crate) fn read_pose_csv(file: &Path, duration: f64) -> Result<CartesianSamples, (usize, String)> {
    let text = read_text(file, MAX_CSV_BYTES, "CSV file").map_err(|message| (0, message))?;
    parse_pose_csv(&text, duration)
}

/// `read_pose_csv` of the file's text (the rows as `csv::timed_rows` reads them).
pub fn parse_pose_csv(text: &str, duration: f64) -> Result<CartesianSamples, (usize, String)> {
    let expected = |n| format!("has {n} values; expected t, x, y, z, qx, qy, qz, qw (8)");
    let Rows { numbers, times, values: rows } = timed_rows(text, &[COLUMNS], expected)?;
    if let Some(i) = rows.iter().position(|v| v[3..].iter().map(|c| c * c).sum::<f64>() < 1e-18) {
        return Err((numbers[i], "the quaternion (qx, qy, qz, qw) is zero".into()));
    }
    if times.len() < 2 {
        return Err((0, format!("needs at least 2 rows of poses, has {}", times.len())));
    }
    let (start, span) = (times[0], times[times.len() - 1] - times[0]);
    let times = times.iter().map(|t| duration * (t - start) / span).collect();
    let points = rows.iter().map(|v| [v[0], v[1], v[2]]).collect();
    let quaternions = rows.iter().map(|v| [v[3], v[4], v[5], v[6]]).collect();
    Ok(CartesianSamples { times, points, orientations: Some(quaternions) })
}
