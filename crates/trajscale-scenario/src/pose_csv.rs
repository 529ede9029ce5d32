//! A sampled tool path of poses from a CSV file: rows `t, x, y, z, qx, qy, qz, qw` [s, m,
//! quaternion], as CAD/CAM tools and MoveIt's Cartesian requests give them. Errors name the row.

use std::path::Path;

use trajscale::robot::multibody::CartesianSamples;

use crate::files::{read_text, MAX_CSV_BYTES};

/// Columns of a row: the time, the position, the quaternion.
const COLUMNS: usize = 8;

/// Reads the poses, their times shifted to start at 0 and scaled to end at `duration` [s].
/// `Err` is `(row or 0 for the file, message)`.
pub(crate) fn read_pose_csv(file: &Path, duration: f64) -> Result<CartesianSamples, (usize, String)> {
    let text = read_text(file, MAX_CSV_BYTES, "CSV file").map_err(|message| (0, message))?;
    let (mut times, mut points, mut quaternions) = (Vec::new(), Vec::new(), Vec::new());
    for (index, line) in text.lines().enumerate() {
        let row = index + 1;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        // A first line that is not numbers is the header.
        if times.is_empty() && cells[0].parse::<f64>().is_err() {
            continue;
        }
        if cells.len() != COLUMNS {
            return Err((row, format!("has {} values; expected t, x, y, z, qx, qy, qz, qw (8)", cells.len())));
        }
        let mut v = [0.0f64; COLUMNS];
        for (column, (cell, out)) in cells.iter().zip(v.iter_mut()).enumerate() {
            *out = cell.parse().map_err(|_| (row, format!("column {}: {cell:?} is not a number", column + 1)))?;
            if !out.is_finite() {
                return Err((row, format!("column {}: {cell} is not a finite number", column + 1)));
            }
        }
        if let Some(&last) = times.last() {
            if !(v[0] > last) {
                return Err((
                    row,
                    format!("time {} is not after the previous row's {last} (times must increase)", v[0]),
                ));
            }
        }
        if v[4..].iter().map(|c| c * c).sum::<f64>() < 1e-18 {
            return Err((row, "the quaternion (qx, qy, qz, qw) is zero".into()));
        }
        times.push(v[0]);
        points.push([v[1], v[2], v[3]]);
        quaternions.push([v[4], v[5], v[6], v[7]]);
    }
    if times.len() < 2 {
        return Err((0, format!("needs at least 2 rows of poses, has {}", times.len())));
    }
    let (start, span) = (times[0], times[times.len() - 1] - times[0]);
    let times = times.iter().map(|t| duration * (t - start) / span).collect();
    Ok(CartesianSamples { times, points, orientations: Some(quaternions) })
}
