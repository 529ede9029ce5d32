//! The speed-aware policy (`docs/speed-aware.md`): a recursive least-squares fit, over the checks,
//! of the error against what speed changes, and the rate that keeps the speed-dependent part on target.
//!
//! The model: `e ≈ e₀ + k₁·‖θ'(s)‖·ṡ + k₂·‖θ''(s)‖·ṡ²`, with `e₀` the part no rate removes (a
//! static sag, an offset) and `k₁, k₂` the sensitivities to the reference's speed and
//! acceleration. Each check adds one sample with exponential forgetting, so the fit follows a
//! configuration-dependent `e₀`. The rate chosen is the largest one at which the predicted
//! speed-dependent part stays within the budget `max(target − e₀, speed_error)`: an error that
//! slowing cannot remove never slows the motion.

use crate::error::{check_positive, Result};

/// Parameters of [`crate::time_scaler::Policy::SpeedAware`], all in the error's unit except `memory`.
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// The fit's state: coefficients `[e₀, k₁, k₂]` and their covariance (row-major 3×3), to save
/// and resume a scaler exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedAwareState {
    /// `[e₀ [error unit], k₁ [error unit per unit/s], k₂ [error unit per unit/s²]]`.
    pub theta: [f64; 3],
    /// Covariance of `theta` (row-major, symmetric).
    pub covariance: [f64; 9],
}

/// The fit's estimate after a check, to show why the policy chose its rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedEstimate {
    /// Static part `max(e₀, 0)` [error unit]: what the fit expects at rest.
    pub static_error: f64,
    /// Sensitivity to the reference speed `max(k₁, 0)` [error unit per unit/s].
    pub speed_gain: f64,
    /// Sensitivity to the reference acceleration `max(k₂, 0)` [error unit per unit/s²].
    pub accel_gain: f64,
    /// Speed-dependent part predicted at the last check's speed [error unit].
    pub speed_error: f64,
    /// Budget of the speed-dependent part [error unit]: `max(target − static_error, speed_error)`.
    pub budget: f64,
}

/// The fit and its last decision (O(1) per check, no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SpeedFit {
    state: SpeedAwareState,
    estimate: Option<SpeedEstimate>,
}

impl SpeedFit {
    /// A fit knowing nothing: coefficients 0, a prior standard deviation of `10·target` on each.
    pub(crate) fn new(p: &SpeedAware) -> Self {
        let v = prior_variance(p);
        let covariance = [v, 0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, v];
        Self { state: SpeedAwareState { theta: [0.0; 3], covariance }, estimate: None }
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
    /// [s] is the time since the previous sample. A non-finite error is not fitted and asks for 0.
    pub(crate) fn check(&mut self, p: &SpeedAware, t_check: f64, e: f64, rate: f64, path: PathSpeed) -> f64 {
        let v = finite_or_zero(path.velocity.abs());
        let w = finite_or_zero(path.acceleration.abs());
        if !e.is_finite() {
            return 0.0;
        }
        let phi = [1.0, v * rate, w * rate * rate];
        self.add(phi, e.abs(), (-t_check / p.memory).exp(), 3.0 * prior_variance(p));
        let [e0, k1, k2] = self.state.theta.map(|c| c.max(0.0));
        let budget = (p.target - e0).max(p.speed_error);
        let (b1, b2) = (k1 * v, k2 * w);
        self.estimate = Some(SpeedEstimate {
            static_error: e0,
            speed_gain: k1,
            accel_gain: k2,
            speed_error: b1 * rate + b2 * rate * rate,
            budget,
        });
        // The largest a with b2·a² + b1·a ≤ budget, in the form that does not cancel.
        let root = b1 + (b1 * b1 + 4.0 * b2 * budget).sqrt();
        if root > 0.0 {
            2.0 * budget / root
        } else {
            f64::INFINITY
        }
    }

    /// Recursive least squares with forgetting `lambda` in (0, 1]; the covariance stops growing
    /// at trace `max_trace` (no excitation must not wind it up).
    fn add(&mut self, phi: [f64; 3], e: f64, lambda: f64, max_trace: f64) {
        let SpeedAwareState { theta, covariance: p } = &mut self.state;
        let mut pphi = [0.0; 3];
        for (i, out) in pphi.iter_mut().enumerate() {
            *out = (0..3).map(|j| p[3 * i + j] * phi[j]).sum();
        }
        let denom = lambda + (0..3).map(|i| phi[i] * pphi[i]).sum::<f64>();
        let residual = e - (0..3).map(|i| theta[i] * phi[i]).sum::<f64>();
        let trace = p[0] + p[4] + p[8];
        let forget = if trace < max_trace { lambda } else { 1.0 };
        for i in 0..3 {
            theta[i] += pphi[i] / denom * residual;
            for j in 0..3 {
                p[3 * i + j] = (p[3 * i + j] - pphi[i] * pphi[j] / denom) / forget;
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
