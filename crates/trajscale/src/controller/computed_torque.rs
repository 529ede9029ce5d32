//! Computed-torque control with a PID-like tracking law (the paper's controller), n joints.
//!
//! `τ = M̂(q)·(q̈_ref + K_d·ė + K_p·e + K_i·∫e) + ĥ(q, q̇)`, `e = q_ref − q`, then each `τ_i` is
//! clamped to `±τ_max,i`. With an exact model and no saturation the error obeys
//! `e⃛ + K_d·ë + K_p·ė + K_i·e = 0` (per joint, in the integral's derivative). Anti-windup as
//! in the [module docs](super).

use super::{check_sample, Controller, PidConfig, PidState};
use crate::error::{check_len, Result};
use crate::robot::Dynamics;

/// Computed-torque controller over a nominal model `D`; holds every buffer it needs, so
/// [`Controller::step`] allocates nothing.
#[derive(Debug, Clone)]
pub struct ComputedTorque<D> {
    model: D,
    config: PidConfig,
    state: PidState,
    mass: Vec<f64>,
    bias: Vec<f64>,
}

impl<D: Dynamics> ComputedTorque<D> {
    /// A controller for `model` (the controller's nominal model) with `config` of the same dof
    /// (gains on accelerations, e.g. [`PidConfig::triple_pole`]).
    pub fn new(model: D, config: PidConfig) -> Result<Self> {
        config.validate()?;
        let n = model.dof();
        check_len("config", n, config.dof())?;
        Ok(Self { model, config, state: PidState::new(n), mass: vec![0.0; n * n], bias: vec![0.0; n] })
    }

    /// The nominal model.
    pub fn model(&self) -> &D {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &PidConfig {
        &self.config
    }

    /// The integral of the error `∫e` [m·s or rad·s] (`len = dof`).
    pub fn integral(&self) -> &[f64] {
        &self.state.integral
    }
}

/// Unsaturated `τ = M̂·(q̈_ref + K_d·ė + K_p·e + K_i·∫e) + ĥ`.
fn torque(c: &PidConfig, mass: &[f64], bias: &[f64], ddq_ref: &[f64], s: &PidState, tau: &mut [f64]) {
    let n = tau.len();
    for (i, t) in tau.iter_mut().enumerate() {
        let row = &mass[i * n..(i + 1) * n];
        *t = bias[i];
        for (j, m) in row.iter().enumerate() {
            let a = ddq_ref[j] + c.kd[j] * s.error_rate[j] + c.kp[j] * s.error[j] + c.ki[j] * s.integral[j];
            *t += m * a;
        }
    }
}

impl<D: Dynamics> Controller for ComputedTorque<D> {
    fn dof(&self) -> usize {
        self.bias.len()
    }

    fn reset(&mut self) {
        self.state.integral.fill(0.0);
    }

    fn torque_limits(&self) -> &[f64] {
        &self.config.torque_limits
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
        let inputs = [("q", q), ("dq", dq), ("q_ref", q_ref), ("dq_ref", dq_ref), ("ddq_ref", ddq_ref)];
        check_sample(self.dof(), dt, inputs, tau)?;
        self.model.mass_and_bias(q, dq, &mut self.mass, &mut self.bias);
        self.state.advance(dt, q, dq, q_ref, dq_ref, &self.config.integral_limit);
        let (config, mass, bias) = (&self.config, &self.mass, &self.bias);
        Ok(self.state.saturated_torque(config, tau, |s, tau| torque(config, mass, bias, ddq_ref, s, tau)))
    }
}
