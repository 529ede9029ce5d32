//! Piecewise quintic Hermite paths: the rest-to-rest quintic, the cubic spline and sampled paths.
//!
//! Every constructor reduces its input to position, velocity and acceleration at knots; each
//! segment is then the unique quintic matching them at both ends (a cubic spline is reproduced
//! exactly, being such a quintic). Evaluation is a binary search and a Horner scheme.

use super::Path;
use crate::error::{check_finite, check_len, check_positive, Error, Result};

/// End conditions of a cubic spline through waypoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Boundary {
    /// Zero velocity at both ends (rest to rest).
    #[default]
    Clamped,
    /// Zero acceleration at both ends.
    Natural,
}

/// A C²-continuous path made of quintic polynomials between knots.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewisePath {
    dof: usize,
    /// Knot times, `knots[0] = 0` [s].
    knots: Vec<f64>,
    /// Coefficients `c0..c5` of each segment and joint (segment-major), in the local
    /// variable `τ = (s − knot) / h` ∈ [0, 1].
    coeffs: Vec<[f64; 6]>,
    /// `1/h` when the knots are uniformly spaced (the segment is then found without a search).
    uniform_inverse_step: Option<f64>,
}

impl PiecewisePath {
    /// Rest-to-rest minimum-jerk quintic from `q0` to `q1` over `duration` [s]
    /// (zero velocity and acceleration at both ends).
    pub fn quintic(q0: &[f64], q1: &[f64], duration: f64) -> Result<Self> {
        check_positive("duration", duration)?;
        check_len("q1", q0.len(), q1.len())?;
        check_finite("q0", q0)?;
        check_finite("q1", q1)?;
        if q0.is_empty() {
            return Err(Error::invalid("q0", "needs at least one joint"));
        }
        let zeros = vec![0.0; 2 * q0.len()];
        let points = [q0, q1].concat();
        Self::from_knots("duration", q0.len(), vec![0.0, duration], &points, &zeros, &zeros)
    }

    /// C²-continuous cubic spline through `points` (row-major, `times.len() × dof`) at `times` [s].
    /// The path's `s` is measured from `times[0]`.
    pub fn spline(times: &[f64], points: &[f64], dof: usize, boundary: Boundary) -> Result<Self> {
        let knots = validate_samples("times", times, "points", points, dof)?;
        let n = knots.len();
        let mut vel = vec![0.0; n * dof];
        let mut acc = vec![0.0; n * dof];
        let mut column = vec![0.0; n];
        for j in 0..dof {
            for (i, y) in column.iter_mut().enumerate() {
                *y = points[i * dof + j];
            }
            let m = spline_second_derivatives(&knots, &column, boundary);
            for i in 0..n {
                let (v, a) = spline_slope_at_knot(&knots, &column, &m, i);
                vel[i * dof + j] = v;
                acc[i * dof + j] = a;
            }
        }
        Self::from_knots("times", dof, knots, points, &vel, &acc)
    }

    /// Path sampled at `s` [s] with positions, velocities and accelerations (each row-major,
    /// `s.len() × dof`); between samples the unique quintic matching both ends is used.
    pub fn sampled(s: &[f64], q: &[f64], dq: &[f64], ddq: &[f64], dof: usize) -> Result<Self> {
        let knots = validate_samples("s", s, "q", q, dof)?;
        check_len("dq", q.len(), dq.len())?;
        check_len("ddq", q.len(), ddq.len())?;
        check_finite("dq", dq)?;
        check_finite("ddq", ddq)?;
        Self::from_knots("s", dof, knots, q, dq, ddq)
    }

    /// The path through the knot values; `time_field` is named if its derivatives overflow.
    fn from_knots(
        time_field: &'static str,
        dof: usize,
        knots: Vec<f64>,
        q: &[f64],
        dq: &[f64],
        ddq: &[f64],
    ) -> Result<Self> {
        let mut coeffs = Vec::with_capacity((knots.len() - 1) * dof);
        for (i, w) in knots.windows(2).enumerate() {
            let h = w[1] - w[0];
            for j in 0..dof {
                let (a, b) = (i * dof + j, (i + 1) * dof + j);
                coeffs.push(hermite_coefficients(h, [q[a], dq[a], ddq[a]], [q[b], dq[b], ddq[b]]));
            }
        }
        Self::with_coefficients(time_field, dof, knots, coeffs)
    }

    /// The path of `coeffs` between `knots`, checked to evaluate finitely (naming `time_field`).
    fn with_coefficients(time_field: &'static str, dof: usize, knots: Vec<f64>, coeffs: Vec<[f64; 6]>) -> Result<Self> {
        let step = knots[1] - knots[0];
        let uniform = knots.windows(2).all(|w| ((w[1] - w[0]) - step).abs() <= 1e-12 * step);
        let path = Self { dof, knots, coeffs, uniform_inverse_step: uniform.then_some(1.0 / step) };
        path.check_finite(time_field)?;
        Ok(path)
    }

    /// Fails, naming `time_field`, unless every evaluation is finite: the duration, each segment's
    /// coefficients and its bounds on `|θ'|`, `|θ''|` (extreme but finite inputs can overflow).
    fn check_finite(&self, time_field: &'static str) -> Result<()> {
        let overflow = |what: &str| {
            Error::invalid(time_field, format!("{what} overflows a float (values too large for their times)"))
        };
        if !self.duration().is_finite() {
            return Err(overflow("the duration"));
        }
        for (seg, rows) in self.coeffs.chunks_exact(self.dof).enumerate() {
            let h = self.knots[seg + 1] - self.knots[seg];
            for c in rows {
                let c = c.map(f64::abs);
                let velocity = (c[1] + 2.0 * c[2] + 3.0 * c[3] + 4.0 * c[4] + 5.0 * c[5]) / h;
                let acceleration = (2.0 * c[2] + 6.0 * c[3] + 12.0 * c[4] + 20.0 * c[5]) / (h * h);
                let position: f64 = c.iter().sum();
                if !(position.is_finite() && velocity.is_finite() && acceleration.is_finite()) {
                    return Err(overflow(&format!("segment {seg}'s position, velocity or acceleration")));
                }
            }
        }
        Ok(())
    }

    /// Index of the segment containing `s` (already clamped to `[0, duration]`).
    fn segment(&self, s: f64) -> usize {
        let last = self.knots.len() - 2;
        let guess = match self.uniform_inverse_step {
            Some(inv) => ((s * inv) as usize).min(last),
            None => self.knots.partition_point(|&k| k <= s).saturating_sub(1).min(last),
        };
        // Rounding in `s·(1/h)` can land one segment off at a knot: step to the right one.
        if guess > 0 && s < self.knots[guess] {
            guess - 1
        } else if guess < last && s >= self.knots[guess + 1] {
            guess + 1
        } else {
            guess
        }
    }

    /// The same geometry run `rate` times as fast (`> 0`): `θ(rate·t)`, exactly, of duration
    /// `T_orig / rate` [s]. (Each segment's polynomial in its local `τ` is unchanged; only the
    /// knot times scale.)
    pub fn time_scaled(&self, rate: f64) -> Result<Self> {
        check_positive("rate", rate)?;
        let knots: Vec<f64> = self.knots.iter().map(|k| k / rate).collect();
        let uniform_inverse_step = self.uniform_inverse_step.map(|inv| inv * rate);
        let path = Self { dof: self.dof, knots, coeffs: self.coeffs.clone(), uniform_inverse_step };
        path.check_finite("rate")?;
        Ok(path)
    }

    /// Knot times [s] (starting at 0).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Each segment's coefficients per joint (segment-major, `(knots − 1) · dof` rows), in the
    /// segment's local variable `τ ∈ [0, 1]`: with [`PiecewisePath::from_parts`], an exact copy.
    pub fn coefficients(&self) -> &[[f64; 6]] {
        &self.coeffs
    }

    /// The path with `knots` [s] (from 0, increasing) and `coefficients` as
    /// [`PiecewisePath::coefficients`] returns them; checked like every constructor.
    pub fn from_parts(dof: usize, knots: Vec<f64>, coefficients: Vec<[f64; 6]>) -> Result<Self> {
        validate_times("knots", &knots, dof)?;
        if knots[0] != 0.0 {
            return Err(Error::invalid("knots", format!("must start at 0, got {}", knots[0])));
        }
        check_len("coefficients", (knots.len() - 1) * dof, coefficients.len())?;
        Self::with_coefficients("coefficients", dof, knots, coefficients)
    }
}

impl Path for PiecewisePath {
    fn dof(&self) -> usize {
        self.dof
    }

    fn duration(&self) -> f64 {
        self.knots[self.knots.len() - 1]
    }

    fn eval(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        // NaN goes to the start: a reference must never be non-finite.
        let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, self.duration()) };
        let seg = self.segment(s);
        let h = self.knots[seg + 1] - self.knots[seg];
        let tau = (s - self.knots[seg]) / h;
        let rows = &self.coeffs[seg * self.dof..(seg + 1) * self.dof];
        for (((c, q), dq), ddq) in rows.iter().zip(q).zip(dq).zip(ddq) {
            *q = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
            let d1 = c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
            let d2 = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
            *dq = d1 / h;
            *ddq = d2 / (h * h);
        }
    }
}

/// Checks times and row-major samples; returns the times shifted to start at 0.
fn validate_samples(
    time_field: &'static str,
    times: &[f64],
    value_field: &'static str,
    values: &[f64],
    dof: usize,
) -> Result<Vec<f64>> {
    validate_times(time_field, times, dof)?;
    check_len(value_field, times.len() * dof, values.len())?;
    check_finite(value_field, values)?;
    let knots: Vec<f64> = times.iter().map(|t| t - times[0]).collect();
    // Shifting to 0 can overflow, and a step below the float spacing of a large time vanishes.
    if let Some(index) = knots.windows(2).position(|w| !(w[1] > w[0] && w[1].is_finite())) {
        return Err(Error::invalid(
            time_field,
            format!("the time span up to index {} is not representable", index + 1),
        ));
    }
    Ok(knots)
}

/// Checks that there are at least two finite, strictly increasing times and a joint.
fn validate_times(time_field: &'static str, times: &[f64], dof: usize) -> Result<()> {
    if times.len() < 2 {
        return Err(Error::TooFewPoints { field: time_field, min: 2, got: times.len() });
    }
    if dof == 0 {
        return Err(Error::invalid("dof", "must be at least 1"));
    }
    check_finite(time_field, times)?;
    if let Some(index) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(Error::NotIncreasing { field: time_field, index: index + 1 });
    }
    Ok(())
}

/// Coefficients in `τ ∈ [0, 1]` of the quintic with position, velocity, acceleration `p0`
/// at `τ = 0` and `p1` at `τ = 1`, for a segment of length `h` [s].
fn hermite_coefficients(h: f64, p0: [f64; 3], p1: [f64; 3]) -> [f64; 6] {
    let (c0, c1, c2) = (p0[0], p0[1] * h, 0.5 * p0[2] * h * h);
    let d = p1[0] - c0 - c1 - c2;
    let v = p1[1] * h - c1 - 2.0 * c2;
    let a = p1[2] * h * h - 2.0 * c2;
    [c0, c1, c2, 10.0 * d - 4.0 * v + 0.5 * a, -15.0 * d + 7.0 * v - a, 6.0 * d - 3.0 * v + 0.5 * a]
}

/// Second derivatives `M_i` of the cubic spline through `(t_i, y_i)` (Thomas algorithm).
fn spline_second_derivatives(t: &[f64], y: &[f64], boundary: Boundary) -> Vec<f64> {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // Tridiagonal system: lower[i]·M[i-1] + diag[i]·M[i] + upper[i]·M[i+1] = rhs[i].
    let (mut lower, mut diag, mut upper, mut rhs) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 1..n - 1 {
        lower[i] = h[i - 1];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        upper[i] = h[i];
        rhs[i] = 6.0 * (slope[i] - slope[i - 1]);
    }
    match boundary {
        Boundary::Clamped => {
            diag[0] = 2.0 * h[0];
            upper[0] = h[0];
            rhs[0] = 6.0 * slope[0];
            lower[n - 1] = h[n - 2];
            diag[n - 1] = 2.0 * h[n - 2];
            rhs[n - 1] = -6.0 * slope[n - 2];
        }
        Boundary::Natural => {
            diag[0] = 1.0;
            diag[n - 1] = 1.0;
        }
    }
    for i in 1..n {
        let w = lower[i] / diag[i - 1];
        diag[i] -= w * upper[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    let mut m = vec![0.0; n];
    m[n - 1] = rhs[n - 1] / diag[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (rhs[i] - upper[i] * m[i + 1]) / diag[i];
    }
    m
}

/// Velocity and acceleration of the spline at knot `i`.
fn spline_slope_at_knot(t: &[f64], y: &[f64], m: &[f64], i: usize) -> (f64, f64) {
    let seg = i.min(t.len() - 2);
    let h = t[seg + 1] - t[seg];
    let chord = (y[seg + 1] - y[seg]) / h;
    let v = if i == seg {
        chord - h * (2.0 * m[seg] + m[seg + 1]) / 6.0
    } else {
        chord + h * (m[seg] + 2.0 * m[seg + 1]) / 6.0
    };
    (v, m[i])
}
