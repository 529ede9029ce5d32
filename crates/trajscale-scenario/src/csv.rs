//! A sampled joint trajectory from a CSV file: rows `t, q1..qn[, dq1..dqn[, ddq1..ddqn]]`, as
//! planners (MoveIt, TOPP-RA, Ruckig) export them, as RFC 4180 allows: an optional UTF-8 byte-order
//! mark, LF or CRLF line ends, an optional header line. Every error names the row and column.

use std::path::Path;

use trajscale::{Boundary, PiecewisePath};

use crate::files::{read_text, MAX_CSV_BYTES};

/// Reads the trajectory for a robot of `dof` joints. Positions only: a C² spline through them
/// (rest to rest); with velocities: accelerations by central differences of the velocities; with
/// both: the samples as they are. `Err` is `(row or 0 for the file, message)`.
pub fn read_csv_path(file: &Path, dof: usize) -> Result<PiecewisePath, (usize, String)> {
    let text = read_text(file, MAX_CSV_BYTES, "CSV file").map_err(|message| (0, message))?;
    parse_csv_path(&text, dof)
}

/// [`read_csv_path`] of the file's text.
pub fn parse_csv_path(text: &str, dof: usize) -> Result<PiecewisePath, (usize, String)> {
    if dof == 0 {
        return Err((0, "the robot has no joints".into()));
    }
    let widths = [dof + 1, 2 * dof + 1, 3 * dof + 1];
    let expected = |n: usize| {
        format!(
            "has {n} values; expected the time then {dof} positions, optionally {dof} velocities and {dof} accelerations ({}, {} or {} values)",
            widths[0], widths[1], widths[2]
        )
    };
    let Rows { times, values: rows, .. } = timed_rows(text, &widths, expected)?;
    if times.len() < 2 {
        return Err((0, format!("needs at least 2 rows of samples, has {}", times.len())));
    }
    let start = times[0];
    let s: Vec<f64> = times.iter().map(|t| t - start).collect();
    let column = |k: usize| -> Vec<f64> { rows.iter().flat_map(|r| r[k * dof..(k + 1) * dof].to_vec()).collect() };
    let built = match rows[0].len() / dof {
        1 => PiecewisePath::spline(&s, &column(0), dof, Boundary::Clamped),
        2 => {
            let dq = column(1);
            let ddq = differentiate(&s, &dq, dof);
            PiecewisePath::sampled(&s, &column(0), &dq, &ddq, dof)
        }
        _ => PiecewisePath::sampled(&s, &column(0), &column(1), &column(2), dof),
    };
    built.map_err(|e| (0, e.to_string()))
}

/// The numeric rows of a CSV text, as RFC 4180 allows: an optional UTF-8 byte-order mark, LF or
/// CRLF line ends, blank lines and `#` comments skipped, an optional header (a first line with no
/// number in it: a mixed line is an error naming its first non-number, never a header that hides
/// a row). Each row has one of `widths` values (else the message of `expected(values)`), all
/// finite, the first (the time) increasing. `Err` is `(row, message)`.
pub(crate) fn timed_rows(
    text: &str,
    widths: &[usize],
    expected: impl Fn(usize) -> String,
) -> Result<Rows, (usize, String)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let (mut numbers, mut times, mut rows) = (Vec::new(), Vec::new(), Vec::<Vec<f64>>::new());
    let mut width = None;
    for (index, line) in text.lines().enumerate() {
        let row = index + 1;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if times.is_empty() && width.is_none() && cells.iter().all(|c| c.parse::<f64>().is_err()) {
            width = Some(cells.len());
            continue;
        }
        if !widths.contains(&cells.len()) {
            return Err((row, expected(cells.len())));
        }
        if let Some(w) = width.filter(|w| *w != cells.len()) {
            let what = if times.is_empty() { "the header has" } else { "the rows before have" };
            return Err((row, format!("has {} values, {what} {w}", cells.len())));
        }
        width = Some(cells.len());
        let mut values = Vec::with_capacity(cells.len());
        for (column, cell) in cells.iter().enumerate() {
            let v: f64 =
                cell.parse().map_err(|_| (row, format!("column {}: {} is not a number", column + 1, shown(cell))))?;
            if !v.is_finite() {
                return Err((row, format!("column {}: {} is not a finite number", column + 1, shown(cell))));
            }
            values.push(v);
        }
        let t = values[0];
        if let Some(&last) = times.last() {
            if !(t > last) {
                return Err((row, format!("time {t} is not after the previous row's {last} (times must increase)")));
            }
        }
        numbers.push(row);
        times.push(t);
        rows.push(values.split_off(1));
    }
    Ok(Rows { numbers, times, values: rows })
}

/// The data rows of a CSV text ([`timed_rows`]).
pub(crate) struct Rows {
    /// Each row's line number (from 1).
    pub numbers: Vec<usize>,
    /// Each row's first value, the time [s].
    pub times: Vec<f64>,
    /// Each row's other values.
    pub values: Vec<Vec<f64>>,
}

/// Derivative of sampled rows by central differences (one-sided at the ends).
fn differentiate(s: &[f64], v: &[f64], dof: usize) -> Vec<f64> {
    let n = s.len();
    let mut out = vec![0.0; v.len()];
    for i in 0..n {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        for j in 0..dof {
            out[i * dof + j] = (v[b * dof + j] - v[a * dof + j]) / (s[b] - s[a]);
        }
    }
    out
}

/// A cell for a message: quoted, at most 40 characters.
fn shown(cell: &str) -> String {
    match cell.char_indices().nth(40) {
        Some((end, _)) => format!("{:?}...", &cell[..end]),
        None => format!("{cell:?}"),
    }
}
