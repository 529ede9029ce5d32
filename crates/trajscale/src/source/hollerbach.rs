//! Hollerbach's uniform time scaling (the paper's Section II-A, eqs. 1-9), offline.
//!
//! Running a path `θ(s)` at a constant rate `c` (`s = c·t`) gives `θ̇ = c·θ'`, `θ̈ = c²·θ''`, so at
//! each point of the path the torque is `τ(c) = c²·τ_a + c·τ_v + τ_0` (eq. 9 with the
//! velocity-linear part kept apart, see [`torque_coefficients`]). [`hollerbach_rate`] finds the
//! largest `c` that keeps every `|τ_i(c)| ≤ limit_i` at every sample, exactly, from the roots of
//! the two quadratics `τ_i(c) = ±limit_i` per sample and joint (no search over `c`);
//! [`retime_uniform`] builds the path run at that rate.
//!
//! # The feasible set of one sample and joint
//!
//! With `a = τ_a,i`, `v = τ_v,i`, `g = τ_0,i`, `L = limit_i`, the rates a sample allows are
//! `S = {c > 0 : −L ≤ a·c² + v·c + g ≤ L}`:
//!
//! - `|g| > L`: the static torque alone (gravity, springs) is out of the limits. Small rates are
//!   never feasible and the path's rest poses cannot be held, so the path is rejected
//!   ([`Error::InvalidConfig`] naming `torque_limits`) instead of looking for a fast "island"
//!   where the dynamic torque happens to cancel the static one.
//! - `|g| ≤ L`: `S` always contains the rates near 0, but need not be an interval: with `a < 0 <
//!   v` (or `v < 0 < a`) the torque first moves towards a limit and then back, and `S` can be
//!   `(0, c₁] ∪ [c₂, c₃]`. The rate kept for the sample is `c_i = sup{C : (0, C] ⊆ S}`, the end
//!   of the connected part that starts at 0: the first positive root of `τ(c) = +L` or
//!   `τ(c) = −L` at which `τ` actually leaves `[−L, L]` (a double root where it only touches
//!   the limit does not end it). Faster islands beyond a gap are ignored, on purpose: there a
//!   slightly slower motion would violate the limits, so a model error or the controller's
//!   feedback would put the motion into the gap.
//!
//! `c* = min_i c_i` over every sample and joint, so every uniform rate in `(0, c*]` keeps the
//! limits at every sample. `c* = 0` (a static torque exactly at its limit and growing with the
//! rate) and `c* = ∞` (no torque depends on the rate, or every limit is infinite) are errors.
//!
//! Between samples the limits are not checked: the torque of the continuous path may exceed a
//! limit by about `h²/8·max|d²τ/ds²|` for a sample spacing `h`; take `samples` accordingly.

use crate::error::{check_finite, check_len, check_positive, Error, Result};
use crate::path::{Path, PiecewisePath};
use crate::robot::{torque_coefficients, Dynamics};

/// The largest constant rate `c` [1] (`s = c·t`, `c > 1` faster than the path's own timing)
/// such that the uniformly scaled motion keeps `|τ_i| ≤ torque_limits_i` [N or N·m]
/// (`len = dof`, each `> 0`, `f64::INFINITY` for none) at `samples ≥ 2` points `s` uniform over
/// `[0, T_orig]` of `path`, for the dynamics `model`. See the module docs for the exact choice
/// where a sample's feasible rates are not an interval.
///
/// Fails with [`Error::InvalidConfig`] naming `torque_limits` if a static torque is beyond its
/// limit (the path is infeasible at any speed), if no positive rate is feasible, or if no rate
/// reaches a limit; with [`Error::SizeMismatch`] (`path`, `torque_limits`) or
/// [`Error::TooFewPoints`] (`samples`) on bad sizes. Allocates only its small buffers.
pub fn hollerbach_rate<D: Dynamics + ?Sized, P: Path + ?Sized>(
    model: &D,
    path: &P,
    torque_limits: &[f64],
    samples: usize,
) -> Result<f64> {
    let n = model.dof();
    if n == 0 {
        return Err(Error::invalid("dof", "the model has no joints"));
    }
    check_len("path", n, path.dof())?;
    check_len("torque_limits", n, torque_limits.len())?;
    if let Some(bad) = torque_limits.iter().find(|l| l.is_nan() || **l <= 0.0) {
        return Err(Error::invalid("torque_limits", format!("must be > 0, got {bad}")));
    }
    if samples < 2 {
        return Err(Error::TooFewPoints { field: "samples", min: 2, got: samples });
    }
    let duration = path.duration();
    check_positive("duration", duration)?;

    let mut buf = [(); 6].map(|_| vec![0.0; n]);
    let [q, dq, ddq, tau_a, tau_v, tau_0] = &mut buf;
    let mut best = f64::INFINITY;
    let mut binding = (0.0, 0);
    for k in 0..samples {
        let s = duration * k as f64 / (samples - 1) as f64;
        path.eval(s, q, dq, ddq);
        torque_coefficients(model, q, dq, ddq, tau_a, tau_v, tau_0)?;
        check_finite("tau_a", tau_a)?;
        check_finite("tau_v", tau_v)?;
        check_finite("tau_0", tau_0)?;
        for i in 0..n {
            let (a, v, g, limit) = (tau_a[i], tau_v[i], tau_0[i], torque_limits[i]);
            if limit == f64::INFINITY {
                continue;
            }
            if g.abs() > limit {
                return Err(Error::invalid(
                    "torque_limits",
                    format!(
                        "joint {i}: the static torque {g} at s = {s} s exceeds the limit {limit}; \
                         the path is infeasible at any speed"
                    ),
                ));
            }
            let c = first_exit(a, v, g - limit).min(first_exit(-a, -v, -g - limit));
            if c < best {
                best = c;
                binding = (s, i);
            }
        }
    }
    if best == 0.0 {
        let (s, i) = binding;
        return Err(Error::invalid(
            "torque_limits",
            format!("joint {i}: at s = {s} s the static torque is at the limit and grows with the rate; no rate > 0 is feasible"),
        ));
    }
    if best == f64::INFINITY {
        return Err(Error::invalid(
            "torque_limits",
            "no rate reaches a limit (the limits are infinite or no torque depends on the rate)",
        ));
    }
    Ok(best)
}

/// The path run at the constant rate `rate` [1] (> 0): sampled at `samples ≥ 2` points `s_k`
/// uniform over `[0, T_orig]`, at clock times `t_k = s_k / rate` [s], with `q = θ(s_k)`,
/// `dq = rate·θ'(s_k)` [unit/s], `ddq = rate²·θ''(s_k)` [unit/s²], as a
/// [`PiecewisePath::sampled`] of duration `T_orig / rate` [s]. Where `path` is itself a
/// [`PiecewisePath`] whose knots are these samples (e.g. [`crate::PaperTask::joint_path`] with
/// the same count), the result is exactly `θ(rate·t)`.
///
/// Fails with [`Error::InvalidConfig`] (`rate`, `duration`) or [`Error::TooFewPoints`]
/// (`samples`).
pub fn retime_uniform<P: Path + ?Sized>(path: &P, rate: f64, samples: usize) -> Result<PiecewisePath> {
    check_positive("rate", rate)?;
    if samples < 2 {
        return Err(Error::TooFewPoints { field: "samples", min: 2, got: samples });
    }
    let duration = path.duration();
    check_positive("duration", duration)?;
    let n = path.dof();
    if n == 0 {
        return Err(Error::invalid("path", "needs at least one joint"));
    }
    let new_duration = duration / rate;
    let mut t = Vec::with_capacity(samples);
    let mut q = vec![0.0; samples * n];
    let mut dq = vec![0.0; samples * n];
    let mut ddq = vec![0.0; samples * n];
    for k in 0..samples {
        let frac = k as f64 / (samples - 1) as f64;
        t.push(new_duration * frac);
        let rows = k * n..(k + 1) * n;
        path.eval(duration * frac, &mut q[rows.clone()], &mut dq[rows.clone()], &mut ddq[rows.clone()]);
        for (v, a) in dq[rows.clone()].iter_mut().zip(&mut ddq[rows]) {
            *v *= rate;
            *a *= rate * rate;
        }
    }
    PiecewisePath::sampled(&t, &q, &dq, &ddq, n)
}

/// For `h(c) = a·c² + v·c + d` with `d ≤ 0` (feasible at `c = 0`): `sup{C ≥ 0 : h ≤ 0 on
/// [0, C]}`, i.e. the first `c ≥ 0` where `h` becomes positive (`∞` if never, `0` if at once or
/// if `d > 0`; NaN coefficients give 0).
pub(crate) fn first_exit(a: f64, v: f64, d: f64) -> f64 {
    if d.is_nan() || d > 0.0 || a.is_nan() || v.is_nan() {
        return 0.0;
    }
    if d == 0.0 {
        // h = c·(a·c + v): leaves at once if it starts upwards.
        return if v > 0.0 || (v == 0.0 && a > 0.0) {
            0.0
        } else if a > 0.0 {
            -v / a
        } else {
            f64::INFINITY
        };
    }
    if a == 0.0 {
        return if v > 0.0 { -d / v } else { f64::INFINITY };
    }
    let disc = v * v - 4.0 * a * d;
    if a < 0.0 && (disc <= 0.0 || v <= 0.0) {
        // Concave, never above 0 (a double root only touches it), or its roots are negative.
        return f64::INFINITY;
    }
    // Real roots (a > 0 gives disc > 0 since d < 0); the cancellation-free pair q/a, d/q.
    let q = -0.5 * (v + v.signum() * disc.sqrt());
    let (r1, r2) = (q / a, d / q);
    let (lo, hi) = if r1 < r2 { (r1, r2) } else { (r2, r1) };
    // a > 0: roots of opposite sign, h ≤ 0 between them. a < 0 < v: both positive, h ≤ 0 below
    // the smaller one.
    if a > 0.0 {
        hi.max(0.0)
    } else {
        lo.max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::first_exit;

    /// The first exit by a fine scan, for comparison.
    fn scan(a: f64, v: f64, d: f64) -> f64 {
        let h = |c: f64| a * c * c + v * c + d;
        let step = 1e-4;
        (1..200_000).map(|k| k as f64 * step).find(|c| h(*c) > 1e-12).map_or(f64::INFINITY, |c| c - step)
    }

    #[test]
    fn first_exit_covers_every_case() {
        let inf = f64::INFINITY;
        // (a, v, d, expected)
        let cases = [
            (1.0, 0.0, -4.0, 2.0),    // convex, symmetric
            (1.0, 3.0, -4.0, 1.0),    // convex, roots -4 and 1
            (1.0, -3.0, -4.0, 4.0),   // convex, roots -1 and 4
            (0.0, 2.0, -4.0, 2.0),    // linear upwards
            (0.0, -2.0, -4.0, inf),   // linear downwards
            (0.0, 0.0, -4.0, inf),    // constant
            (-1.0, 0.0, -4.0, inf),   // concave, below 0
            (-1.0, -5.0, -4.0, inf),  // concave, roots negative
            (-1.0, 5.0, -4.0, 1.0),   // concave, crosses at 1 (and back at 4: a gap)
            (-1.0, 4.0, -4.0, inf),   // concave, touches 0 at c = 2 only
            (1.0, 1.0, 0.0, 0.0),     // at the limit, growing
            (1.0, -2.0, 0.0, 2.0),    // at the limit, first falling
            (-1.0, -2.0, 0.0, inf),   // at the limit, falling for good
            (0.0, 0.0, 0.0, inf),     // at the limit, constant
            (1e-300, 1.0, -1.0, 1.0), // nearly linear (no cancellation)
        ];
        for (a, v, d, want) in cases {
            let got = first_exit(a, v, d);
            if want == inf {
                assert_eq!(got, inf, "{a} {v} {d}");
            } else {
                assert!((got - want).abs() <= 1e-12 * want.max(1.0), "{a} {v} {d}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn first_exit_matches_a_scan() {
        for a in [-3.0, -0.5, 0.0, 0.5, 3.0] {
            for v in [-4.0, -1.0, 0.0, 1.0, 4.0] {
                for d in [-5.0, -1.0, -0.1] {
                    let (got, want) = (first_exit(a, v, d), scan(a, v, d));
                    if want == f64::INFINITY {
                        assert_eq!(got, want, "{a} {v} {d}");
                    } else {
                        assert!((got - want).abs() < 2e-4, "{a} {v} {d}: {got} vs {want}");
                    }
                }
            }
        }
    }
}
