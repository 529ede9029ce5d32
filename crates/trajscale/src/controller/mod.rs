//! Computed-torque control with a PID-like tracking law, integral anti-windup and saturation.
//!
//! `τ = M̂(q)·(q̈_ref + K_d·ė + K_p·e + K_i·∫e) + ĥ(q, q̇)`, `e = q_ref − q`, then each `τ_i` is
//! clamped to `±τ_max,i`. With an exact model and no saturation the error obeys
//! `e⃛ + K_d·ë + K_p·ė + K_i·e = 0` (per joint, in the integral's derivative).
//!
//! Anti-windup, two parts:
//! - every `∫e_i` is clamped to `±integral_limit_i`. The default, [`DEFAULT_INTEGRAL_LIMIT`]
//!   (0.02 m·s or rad·s), gives `K_i·0.02 = 20` m/s² or rad/s² with the default gains: about
//!   the acceleration the paper's actuators can add beyond the model (250 N / 12.4 kg ≈ 20 m/s²,
//!   12 N·m / 0.5 kg·m² ≈ 24 rad/s²), so the integral alone never asks for much more than full
//!   torque, yet can cancel the plant's unmodelled friction and a few kg of payload;
//! - conditional integration (on by default): in a sample whose torque saturates, no `|∫e_i|` is
//!   allowed to grow (that sample's increment is dropped for the growing components and the
//!   torque recomputed). The integral thus does not accumulate while the actuators cannot act on
//!   the error, e.g. during the paper's large initial error.

use crate::error::{check_finite, check_len, check_positive, Error, Result};
use crate::robot::Dynamics;
use crate::tracking::Reference;

/// Default bound on each integral of the error [m·s or rad·s]; see the module docs.
pub const DEFAULT_INTEGRAL_LIMIT: f64 = 0.02;

/// Gains, limits and anti-windup of a [`ComputedTorque`] controller (every vector `len = dof`).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerConfig {
    /// Proportional gains `K_p` [1/s²] (≥ 0).
    pub kp: Vec<f64>,
    /// Derivative gains `K_d` [1/s] (≥ 0).
    pub kd: Vec<f64>,
    /// Integral gains `K_i` [1/s³] (≥ 0).
    pub ki: Vec<f64>,
    /// Bounds on `|∫e_i|` [m·s or rad·s] (≥ 0, `f64::INFINITY` for none).
    pub integral_limit: Vec<f64>,
    /// Actuator limits `|τ_i| ≤ tau_max_i` [N or N·m] (> 0, `f64::INFINITY` for none).
    pub tau_max: Vec<f64>,
    /// Freeze the growth of the integral in samples whose torque saturates.
    pub conditional_integration: bool,
}

impl ControllerConfig {
    /// Gains from a triple pole at `−omega` [rad/s] for every joint: `K_d = 3ω`, `K_p = 3ω²`,
    /// `K_i = ω³`; integral limit [`DEFAULT_INTEGRAL_LIMIT`], conditional integration on,
    /// actuator limits `tau_max` [N or N·m] (`len = dof`).
    pub fn triple_pole(omega: f64, tau_max: &[f64]) -> Result<Self> {
        check_positive("omega", omega)?;
        let n = tau_max.len();
        let config = Self {
            kp: vec![3.0 * omega * omega; n],
            kd: vec![3.0 * omega; n],
            ki: vec![omega * omega * omega; n],
            integral_limit: vec![DEFAULT_INTEGRAL_LIMIT; n],
            tau_max: tau_max.to_vec(),
            conditional_integration: true,
        };
        config.validate()?;
        Ok(config)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.tau_max.len()
    }

    /// Checks lengths (all equal, ≥ 1) and ranges.
    pub fn validate(&self) -> Result<()> {
        let n = self.dof();
        if n == 0 {
            return Err(Error::invalid("tau_max", "needs at least one joint"));
        }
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
        if self.tau_max.iter().any(|x| x.is_nan() || *x <= 0.0) {
            return Err(Error::invalid("tau_max", format!("must be > 0, got {:?}", self.tau_max)));
        }
        Ok(())
    }
}

/// Computed-torque controller over a nominal model `D`; holds every buffer it needs, so
/// [`ComputedTorque::step`] allocates nothing.
#[derive(Debug, Clone)]
pub struct ComputedTorque<D> {
    model: D,
    config: ControllerConfig,
    integral: Vec<f64>,
    integral_before: Vec<f64>,
    mass: Vec<f64>,
    bias: Vec<f64>,
    error: Vec<f64>,
    error_rate: Vec<f64>,
}

impl<D: Dynamics> ComputedTorque<D> {
    /// A controller for `model` (the controller's nominal model) with `config` of the same dof.
    pub fn new(model: D, config: ControllerConfig) -> Result<Self> {
        config.validate()?;
        let n = model.dof();
        check_len("config", n, config.dof())?;
        Ok(Self {
            model,
            config,
            integral: vec![0.0; n],
            integral_before: vec![0.0; n],
            mass: vec![0.0; n * n],
            bias: vec![0.0; n],
            error: vec![0.0; n],
            error_rate: vec![0.0; n],
        })
    }

    /// The nominal model.
    pub fn model(&self) -> &D {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The integral of the error `∫e` [m·s or rad·s] (`len = dof`).
    pub fn integral(&self) -> &[f64] {
        &self.integral
    }

    /// Clears the integral.
    pub fn reset(&mut self) {
        self.integral.fill(0.0);
    }

    /// One control sample: integrates the error over `dt` [s] (≥ 0), writes the applied
    /// (saturated) torque [N or N·m] into `tau` and returns whether any component saturated.
    /// `q`, `dq` are the measured state; `q_ref`, `dq_ref`, `ddq_ref` the reference (every slice
    /// `len = dof`).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        dt: f64,
        q: &[f64],
        dq: &[f64],
        q_ref: &[f64],
        dq_ref: &[f64],
        ddq_ref: &[f64],
        tau: &mut [f64],
    ) -> Result<bool> {
        self.check_inputs(dt, [("q", q), ("dq", dq), ("q_ref", q_ref), ("dq_ref", dq_ref), ("ddq_ref", ddq_ref)])?;
        check_len("tau", self.integral.len(), tau.len())?;
        self.model.mass_and_bias(q, dq, &mut self.mass, &mut self.bias);
        self.integrate(dt, q, dq, q_ref, dq_ref);
        self.torque(ddq_ref, tau);
        if self.config.conditional_integration && self.saturates(tau) && self.drop_growth() {
            self.torque(ddq_ref, tau);
        }
        Ok(self.saturate(tau))
    }

    /// [`ComputedTorque::step`] with the reference of a [`crate::TrackingScaler`].
    pub fn step_reference(
        &mut self,
        dt: f64,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        tau: &mut [f64],
    ) -> Result<bool> {
        self.step(dt, q, dq, &reference.q, &reference.dq, &reference.ddq, tau)
    }

    fn check_inputs(&self, dt: f64, inputs: [(&'static str, &[f64]); 5]) -> Result<()> {
        if !dt.is_finite() || dt < 0.0 {
            return Err(Error::invalid("dt", format!("must be finite and ≥ 0, got {dt}")));
        }
        for (field, v) in inputs {
            check_len(field, self.integral.len(), v.len())?;
            check_finite(field, v)?;
        }
        Ok(())
    }

    /// Errors, and the clamped integral advanced by `e·dt` (the previous one kept).
    fn integrate(&mut self, dt: f64, q: &[f64], dq: &[f64], q_ref: &[f64], dq_ref: &[f64]) {
        self.integral_before.copy_from_slice(&self.integral);
        for i in 0..self.integral.len() {
            self.error[i] = q_ref[i] - q[i];
            self.error_rate[i] = dq_ref[i] - dq[i];
            let bound = self.config.integral_limit[i];
            self.integral[i] = (self.integral[i] + self.error[i] * dt).clamp(-bound, bound);
        }
    }

    /// Unsaturated `τ = M̂·(q̈_ref + K_d·ė + K_p·e + K_i·∫e) + ĥ`.
    fn torque(&self, ddq_ref: &[f64], tau: &mut [f64]) {
        let n = tau.len();
        let c = &self.config;
        for (i, t) in tau.iter_mut().enumerate() {
            let row = &self.mass[i * n..(i + 1) * n];
            *t = self.bias[i];
            for (j, m) in row.iter().enumerate() {
                let a =
                    ddq_ref[j] + c.kd[j] * self.error_rate[j] + c.kp[j] * self.error[j] + c.ki[j] * self.integral[j];
                *t += m * a;
            }
        }
    }

    fn saturates(&self, tau: &[f64]) -> bool {
        tau.iter().zip(&self.config.tau_max).any(|(t, m)| t.abs() > *m)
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

    /// Clamps `tau` to the limits; true if any component was clamped.
    fn saturate(&self, tau: &mut [f64]) -> bool {
        let mut clamped = false;
        for (t, m) in tau.iter_mut().zip(&self.config.tau_max) {
            if t.abs() > *m {
                *t = t.clamp(-m, *m);
                clamped = true;
            }
        }
        clamped
    }
}
