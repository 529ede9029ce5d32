//! The speed-aware policy (`docs/speed-aware.md`): a recursive least-squares fit, over the checks,
//! of the error against what speed changes, and the rate that keeps the speed-dependent part on target.
//!
//! The model: `e ≈ e₀ + k₁·x₁ + k₂·x₂` with `x₁ = ‖θ'(s)‖·ṡ`, `x₂ = ‖θ''(s)‖·ṡ²`: `e₀` is the
//! part no rate removes (a static sag that changes with the configuration, an offset), `k₁, k₂ ≥ 0`
//! the sensitivities to the reference's speed and acceleration. The gains are fitted to the
//! *changes* between consecutive checks, `Δe ≈ k₁·Δx₁ + k₂·Δx₂`, so that an error that changes
//! along the path while the speed does not is not taken for a speed effect; each residual is
//! clipped to `±target` (one transient cannot teach a gain) and old samples are forgotten with
//! time constant `memory`. Then `e₀ = e − k₁·x₁ − k₂·x₂`, and the rate chosen is the largest at
//! which the predicted speed-dependent part stays within `max(target − e₀, speed_error)`: an error
//! that slowing cannot remove never slows the motion.

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, Result};

/// Parameters of [`crate::time_scaler::Policy::SpeedAware`], all in the error's unit except `memory`
/// (in files each defaulted).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpeedAware {
    /// Total error to aim at [error unit] (> 0).
    pub target: f64,
    /// Speed-dependent error always allowed [error unit] (> 0): the budget when the static part
    /// alone reaches `target`.
    pub speed_error: f64,
    /// Time constant of the fit's forgetting [s] (> 0): samples older than this weigh `1/e`.
    pub memory: f64,
}

impl Default for SpeedAware {
    /// Target 2, always-allowed speed error 0.5 (the hyperbolic `e_ok` and the paper's `e1`, in
    /// the error's unit), memory 1 s.
    fn default() -> Self {
        Self { target: 2.0, speed_error: 0.5, memory: 1.0 }
    }
}

impl SpeedAware {
    /// Checks the ranges; the error names the field.
    pub fn validate(&self) -> Result<()> {
        check_positive("target", self.target)?;
        check_positive("speed_error", self.speed_error)?;
        check_positive("memory", self.memory)
    }
}

/// What the reference is doing at a check, along the path: `‖θ'(s)‖` and `‖θ''(s)‖` (joint
/// space, per second of original time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSpeed {
    /// `‖θ'(s)‖` [unit/s].
    pub velocity: f64,
    /// `‖θ''(s)‖` [unit/s²].
    pub acceleration: f64,
}

impl PathSpeed {
    /// A scalar-error scaler knows no path: the rate itself is the speed (`‖θ'‖ = 1`, `θ'' = 0`).
    pub const UNIT: PathSpeed = PathSpeed { velocity: 1.0, acceleration: 0.0 };
}

/// The fit's state, to save and resume a scaler exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedAwareState {
    /// `[k₁ [error unit per unit/s], k₂ [error unit per unit/s²]]` (≥ 0).
    pub gains: [f64; 2],
    /// Covariance of the gains (row-major 2×2, symmetric).
    pub covariance: [f64; 4],
    /// The last check's `[e, x₁, x₂]` (NaN before the first, or after a failed sensor).
    pub last: [f64; 3],
}

/// The fit's estimate after a check, to show why the policy chose its rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedEstimate {
    /// Static part `max(e − k₁·x₁ − k₂·x₂, 0)` [error unit]: the error no rate removes.
    pub static_error: f64,
    /// Sensitivity to the reference speed `k₁` [error unit per unit/s].
    pub speed_gain: f64,
    /// Sensitivity to the reference acceleration `k₂` [error unit per unit/s²].
    pub accel_gain: f64,
    /// Speed-dependent part at the check, `k₁·x₁ + k₂·x₂` [error unit].
    pub speed_error: f64,
    /// Budget of the speed-dependent part [error unit]: `max(target − static_error, speed_error)`.
    pub budget: f64,
}

/// The fit and its last estimate (O(1) per check, no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SpeedFit {
    state: SpeedAwareState,
    estimate: Option<SpeedEstimate>,
}

impl SpeedFit {
    /// A fit knowing nothing: gains 0 with a prior standard deviation of `10·target` each.
    pub(crate) fn new(p: &SpeedAware) -> Self {
        let v = prior_variance(p);
        Self::from_state(SpeedAwareState { gains: [0.0; 2], covariance: [v, 0.0, 0.0, v], last: [f64::NAN; 3] })
    }

    /// A fit resumed from `state` (the estimate is recomputed at the next check).
    pub(crate) fn from_state(state: SpeedAwareState) -> Self {
        Self { state, estimate: None }
    }

    /// The fit's state.
    pub(crate) fn state(&self) -> SpeedAwareState {
        self.state
    }

    /// The estimate after the last check (`None` before the first).
    pub(crate) fn estimate(&self) -> Option<SpeedEstimate> {
        self.estimate
    }

    /// One check: adds the sample (error `e` measured while the rate was `rate` at `path`) and
    /// returns the rate [1] the policy asks for (may be infinite: the caller clamps it). `t_check`
    /// [s] is the time since the previous check. A non-finite error is not fitted and asks for 0.
    pub(crate) fn check(&mut self, p: &SpeedAware, t_check: f64, e: f64, rate: f64, path: PathSpeed) -> f64 {
        let v = finite_or_zero(path.velocity.abs());
        let w = finite_or_zero(path.acceleration.abs());
        if !e.is_finite() {
            self.state.last = [f64::NAN; 3];
            return 0.0;
        }
        let (e, x) = (e.abs(), [v * rate, w * rate * rate]);
        let [e_last, x1_last, x2_last] = self.state.last;
        if e_last.is_finite() {
            let lambda = (-t_check / p.memory).exp();
            self.add([x[0] - x1_last, x[1] - x2_last], e - e_last, lambda, p.target, 2.0 * prior_variance(p));
        }
        self.state.last = [e, x[0], x[1]];
        let [k1, k2] = self.state.gains;
        let speed_error = k1 * x[0] + k2 * x[1];
        let static_error = (e - speed_error).max(0.0);
        let budget = (p.target - static_error).max(p.speed_error);
        self.estimate = Some(SpeedEstimate { static_error, speed_gain: k1, accel_gain: k2, speed_error, budget });
        // The largest a with b2·a² + b1·a ≤ budget, in the form that does not cancel.
        let (b1, b2) = (k1 * v, k2 * w);
        let root = b1 + (b1 * b1 + 4.0 * b2 * budget).sqrt();
        if root > 0.0 {
            2.0 * budget / root
        } else {
            f64::INFINITY
        }
    }

    /// Recursive least squares of `de ≈ k·dx` with forgetting `lambda` in (0, 1], the residual
    /// clipped to `±clip`, the gains kept ≥ 0; the covariance stops growing at trace `max_trace`
    /// (no excitation must not wind it up).
    fn add(&mut self, dx: [f64; 2], de: f64, lambda: f64, clip: f64, max_trace: f64) {
        let SpeedAwareState { gains, covariance: p, .. } = &mut self.state;
        let pdx = [p[0] * dx[0] + p[1] * dx[1], p[2] * dx[0] + p[3] * dx[1]];
        let denom = lambda + dx[0] * pdx[0] + dx[1] * pdx[1];
        let residual = (de - gains[0] * dx[0] - gains[1] * dx[1]).clamp(-clip, clip);
        let forget = if p[0] + p[3] < max_trace { lambda } else { 1.0 };
        for i in 0..2 {
            gains[i] = (gains[i] + pdx[i] / denom * residual).max(0.0);
            for j in 0..2 {
                p[2 * i + j] = (p[2 * i + j] - pdx[i] * pdx[j] / denom) / forget;
            }
        }
    }
}

fn prior_variance(p: &SpeedAware) -> f64 {
    (10.0 * p.target).powi(2)
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}
