//! Controllers: the [`Controller`] trait (joint references in, saturated torques out, once per
//! control sample) and three laws for any number of joints: the paper's computed-torque PID on a
//! nominal model ([`ComputedTorque`]), PD with the nominal model's gravity ([`PdGravity`]) and
//! independent-joint PID without a model ([`IndependentPid`], what most industrial drives do).
//! Each clamps its torque to its configured limits `torque_limits`.
//!
//! The PID laws share their anti-windup, two parts:
//! - every `∫e_i` is clamped to `±integral_limit_i`. The default, [`DEFAULT_INTEGRAL_LIMIT`]
//!   (0.02 m·s or rad·s), gives `K_i·0.02 = 20` m/s² or rad/s² with the default computed-torque
//!   gains: about the acceleration the paper's actuators can add beyond the model (250 N / 12.4 kg
//!   ≈ 20 m/s², 12 N·m / 0.5 kg·m² ≈ 24 rad/s²), so the integral alone never asks for much more
//!   than full torque, yet can cancel the plant's unmodelled friction and a few kg of payload;
//! - conditional integration (on by default): in a sample whose torque saturates, no `|∫e_i|` is
//!   allowed to grow (that sample's increment is dropped for the growing components and the
//!   torque recomputed). The integral thus does not accumulate while the actuators cannot act on
//!   the error, e.g. during the paper's large initial error.

mod computed_torque;
mod independent_pid;
mod pd_gravity;

pub use computed_torque::ComputedTorque;
pub use independent_pid::IndependentPid;
pub use pd_gravity::{PdConfig, PdGravity};

use crate::error::{check_finite, check_len, check_positive, Error, Result};
use crate::tracking::Reference;

/// Default bound on each integral of the error [m·s or rad·s]; see the module docs.
pub const DEFAULT_INTEGRAL_LIMIT: f64 = 0.02;

/// A feedback law run once per control sample. Implementations hold every buffer they need:
/// [`Controller::step`] allocates nothing.
pub trait Controller {
    /// Number of joints.
    fn dof(&self) -> usize;

    /// Forgets the past (integrals), as at the start of a motion.
    fn reset(&mut self);

    /// The actuator limits `|τ_i| ≤ torque_limits_i` it saturates at [N or N·m] (`len = dof`).
    fn torque_limits(&self) -> &[f64];

    /// One control sample of period `dt` [s] (finite, ≥ 0): from the measured state `q`, `dq`
    /// and the reference `q_ref`, `dq_ref`, `ddq_ref` (every slice `len = dof`, finite), writes
    /// the applied torque [N or N·m], clamped to [`Controller::limits`], into `tau` and returns
    /// whether any component was clamped. Fails naming the first bad input.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        dt: f64,
        q: &[f64],
        dq: &[f64],
        q_ref: &[f64],
        dq_ref: &[f64],
        ddq_ref: &[f64],
        tau: &mut [f64],
    ) -> Result<bool>;

    /// [`Controller::step`] with the reference of a [`crate::tracking::TrackingScaler`].
    fn step_reference(
        &mut self,
        dt: f64,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        tau: &mut [f64],
    ) -> Result<bool> {
        self.step(dt, q, dq, &reference.q, &reference.dq, &reference.ddq, tau)
    }
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn dof(&self) -> usize {
        (**self).dof()
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn torque_limits(&self) -> &[f64] {
        (**self).torque_limits()
    }
    fn step(
        &mut self,
        dt: f64,
        q: &[f64],
        dq: &[f64],
        q_ref: &[f64],
        dq_ref: &[f64],
        ddq_ref: &[f64],
        tau: &mut [f64],
    ) -> Result<bool> {
        (**self).step(dt, q, dq, q_ref, dq_ref, ddq_ref, tau)
    }
}

/// Gains, limits and anti-windup of a PID law (every vector `len = dof`). The gains' units are
/// the law's: [`ComputedTorque`] acts on accelerations (`K_p` [1/s²], `K_d` [1/s], `K_i`
/// [1/s³]), [`IndependentPid`] on torques (`K_p` [N/m or N·m/rad], `K_d` [N·s/m or N·m·s/rad],
/// `K_i` [N/(m·s) or N·m/(rad·s)]).
#[derive(Debug, Clone, PartialEq)]
pub struct PidConfig {
    /// Proportional gains `K_p` (≥ 0).
    pub kp: Vec<f64>,
    /// Derivative gains `K_d` (≥ 0).
    pub kd: Vec<f64>,
    /// Integral gains `K_i` (≥ 0).
    pub ki: Vec<f64>,
    /// Bounds on `|∫e_i|` [m·s or rad·s] (≥ 0, `f64::INFINITY` for none).
    pub integral_limit: Vec<f64>,
    /// Actuator limits `|τ_i| ≤ torque_limits_i` [N or N·m] (> 0, `f64::INFINITY` for none).
    pub torque_limits: Vec<f64>,
    /// Freeze the growth of the integral in samples whose torque saturates.
    pub conditional_integration: bool,
}

impl PidConfig {
    /// Computed-torque gains from a triple pole at `−omega` [rad/s] for every joint: `K_d = 3ω`,
    /// `K_p = 3ω²`, `K_i = ω³`; integral limit [`DEFAULT_INTEGRAL_LIMIT`], conditional integration
    /// on, actuator limits `torque_limits` [N or N·m] (`len = dof`). With a model error-free, the error
    /// of each joint obeys `e⃛ + K_d·ë + K_p·ė + K_i·e = 0`.
    pub fn triple_pole(omega: f64, torque_limits: &[f64]) -> Result<Self> {
        check_positive("omega", omega)?;
        let n = torque_limits.len();
        let config = Self {
            kp: vec![3.0 * omega * omega; n],
            kd: vec![3.0 * omega; n],
            ki: vec![omega * omega * omega; n],
            integral_limit: vec![DEFAULT_INTEGRAL_LIMIT; n],
            torque_limits: torque_limits.to_vec(),
            conditional_integration: true,
        };
        config.validate()?;
        Ok(config)
    }

    /// The same gains in torque units for joints of inertia `inertia_i` [kg or kg·m²] (each
    /// finite, > 0): every gain times its joint's inertia. On decoupled joints of exactly that
    /// inertia and no other force, [`IndependentPid`] with these gains gives the error dynamics
    /// [`ComputedTorque`] gives with the original ones.
    pub fn times_inertia(mut self, inertia: &[f64]) -> Result<Self> {
        check_len("inertia", self.dof(), inertia.len())?;
        if let Some(bad) = inertia.iter().find(|j| !(j.is_finite() && **j > 0.0)) {
            return Err(Error::invalid("inertia", format!("must be finite and > 0, got {bad}")));
        }
        for gains in [&mut self.kp, &mut self.kd, &mut self.ki] {
            for (k, j) in gains.iter_mut().zip(inertia) {
                *k *= j;
            }
        }
        Ok(self)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.torque_limits.len()
    }

    /// Checks lengths (all equal, ≥ 1) and ranges.
    pub fn validate(&self) -> Result<()> {
        let n = check_limits(&self.torque_limits)?;
        for (field, v) in
            [("kp", &self.kp), ("kd", &self.kd), ("ki", &self.ki), ("integral_limit", &self.integral_limit)]
        {
            check_len(field, n, v.len())?;
            if v.iter().any(|x| x.is_nan() || *x < 0.0) {
                return Err(Error::invalid(field, format!("must be ≥ 0, got {v:?}")));
            }
        }
        check_finite("kp", &self.kp)?;
        check_finite("kd", &self.kd)?;
        check_finite("ki", &self.ki)?;
        Ok(())
    }
}

/// Checks actuator limits (≥ 1 joint, each > 0); returns the number of joints.
fn check_limits(torque_limits: &[f64]) -> Result<usize> {
    if torque_limits.is_empty() {
        return Err(Error::invalid("torque_limits", "needs at least one joint"));
    }
    if torque_limits.iter().any(|x| x.is_nan() || *x <= 0.0) {
        return Err(Error::invalid("torque_limits", format!("must be > 0, got {torque_limits:?}")));
    }
    Ok(torque_limits.len())
}

/// Checks a sample's period, the lengths and finiteness of its inputs and the output's length:
/// one branch-light pass when all is well (the hot path of every law), the error named by
/// [`sample_error`] otherwise.
#[inline]
fn check_sample(dof: usize, dt: f64, inputs: [(&'static str, &[f64]); 5], tau: &[f64]) -> Result<()> {
    let fine = dt.is_finite()
        && dt >= 0.0
        && tau.len() == dof
        && inputs.iter().all(|(_, v)| v.len() == dof && v.iter().all(|x| x.is_finite()));
    if fine {
        Ok(())
    } else {
        sample_error(dof, dt, inputs, tau)
    }
}

/// The first problem of a sample, in order: `dt`, each input's length then finiteness, `tau`.
#[cold]
fn sample_error(dof: usize, dt: f64, inputs: [(&'static str, &[f64]); 5], tau: &[f64]) -> Result<()> {
    if !dt.is_finite() || dt < 0.0 {
        return Err(Error::invalid("dt", format!("must be finite and ≥ 0, got {dt}")));
    }
    for (field, v) in inputs {
        check_len(field, dof, v.len())?;
        check_finite(field, v)?;
    }
    check_len("tau", dof, tau.len())
}

/// The errors `e = q_ref − q`, `ė = q̇_ref − q̇` and the clamped integral `∫e` of a PID law, with
/// the previous integral kept for conditional integration.
#[derive(Debug, Clone)]
struct PidState {
    error: Vec<f64>,
    error_rate: Vec<f64>,
    integral: Vec<f64>,
    integral_before: Vec<f64>,
}

impl PidState {
    fn new(dof: usize) -> Self {
        Self {
            error: vec![0.0; dof],
            error_rate: vec![0.0; dof],
            integral: vec![0.0; dof],
            integral_before: vec![0.0; dof],
        }
    }

    /// Errors, and the integral advanced by `e·dt` and clamped to `±limit` (the previous one kept).
    #[inline]
    fn advance(&mut self, dt: f64, q: &[f64], dq: &[f64], q_ref: &[f64], dq_ref: &[f64], limit: &[f64]) {
        for i in 0..self.integral.len() {
            self.integral_before[i] = self.integral[i];
            self.error[i] = q_ref[i] - q[i];
            self.error_rate[i] = dq_ref[i] - dq[i];
            let bound = limit[i];
            self.integral[i] = (self.integral[i] + self.error[i] * dt).clamp(-bound, bound);
        }
    }

    /// Undoes this sample's growth of `|∫e_i|`; true if anything changed.
    fn drop_growth(&mut self) -> bool {
        let mut changed = false;
        for (now, before) in self.integral.iter_mut().zip(&self.integral_before) {
            if now.abs() > before.abs() {
                *now = *before;
                changed = true;
            }
        }
        changed
    }

    /// The PID law's torque from `torque(state, tau)`, the sample's integral growth dropped and
    /// the torque recomputed if it saturates (conditional integration); then clamped to
    /// `torque_limits`. True if any component was clamped.
    fn saturated_torque(
        &mut self,
        config: &PidConfig,
        tau: &mut [f64],
        mut torque: impl FnMut(&Self, &mut [f64]),
    ) -> bool {
        torque(self, tau);
        if config.conditional_integration && exceeds(tau, &config.torque_limits) && self.drop_growth() {
            torque(self, tau);
        }
        saturate(tau, &config.torque_limits)
    }
}

fn exceeds(tau: &[f64], torque_limits: &[f64]) -> bool {
    tau.iter().zip(torque_limits).any(|(t, m)| t.abs() > *m)
}

/// Clamps `tau` to `±torque_limits`; true if any component was clamped.
fn saturate(tau: &mut [f64], torque_limits: &[f64]) -> bool {
    let mut clamped = false;
    for (t, m) in tau.iter_mut().zip(torque_limits) {
        if t.abs() > *m {
            *t = t.clamp(-m, *m);
            clamped = true;
        }
    }
    clamped
}
