//! Independent-joint PID, what most industrial drives do: each joint's torque from its own error
//! alone, no model, no coupling, `τ_i = K_p,i·e_i + K_d,i·ė_i + K_i,i·∫e_i`, clamped to
//! `±τ_max,i`. Anti-windup as in the [module docs](super).

use super::{check_sample, Controller, PidConfig, PidState};
use crate::error::Result;

/// Independent-joint PID controller; holds every buffer it needs, so [`Controller::step`]
/// allocates nothing.
#[derive(Debug, Clone)]
pub struct IndependentPid {
    config: PidConfig,
    state: PidState,
}

impl IndependentPid {
    /// A controller with `config` (gains on torques, e.g. [`PidConfig::times_inertia`]).
    pub fn new(config: PidConfig) -> Result<Self> {
        config.validate()?;
        let state = PidState::new(config.dof());
        Ok(Self { config, state })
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

/// Unsaturated `τ_i = K_p,i·e_i + K_d,i·ė_i + K_i,i·∫e_i`.
fn torque(c: &PidConfig, s: &PidState, tau: &mut [f64]) {
    for (i, t) in tau.iter_mut().enumerate() {
        *t = c.kp[i] * s.error[i] + c.kd[i] * s.error_rate[i] + c.ki[i] * s.integral[i];
    }
}

impl Controller for IndependentPid {
    fn dof(&self) -> usize {
        self.config.dof()
    }

    fn reset(&mut self) {
        self.state.integral.fill(0.0);
    }

    fn torque_limits(&self) -> &[f64] {
        &self.config.torque_limits
    }

    /// `ddq_ref` is checked but not used (no model to turn it into a torque).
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
        self.state.advance(dt, q, dq, q_ref, dq_ref, &self.config.integral_limit);
        let config = &self.config;
        Ok(self.state.saturated_torque(config, tau, |s, tau| torque(config, s, tau)))
    }
}
