//! PD control with gravity compensation from a nominal model: `τ = K_p·e + K_d·ė + ĝ(q)`, with
//! `ĝ(q) = ĥ(q, 0)` the model's static forces (gravity, springs), each `τ_i` then clamped to
//! `±τ_max,i`. It holds a point without steady error if the model's static forces are exact,
//! and is stable for any positive gains (Takegaki & Arimoto, 1981); it tracks a moving
//! reference with an error that shrinks as the gains grow.

use super::{check_limits, check_sample, saturate, Controller};
use crate::error::{check_len, check_non_negative, Result};
use crate::robot::Dynamics;

/// Gains and limits of a [`PdGravity`] controller (every vector `len = dof`).
#[derive(Debug, Clone, PartialEq)]
pub struct PdConfig {
    /// Proportional gains `K_p` [N/m or N·m/rad] (finite, ≥ 0).
    pub kp: Vec<f64>,
    /// Derivative gains `K_d` [N·s/m or N·m·s/rad] (finite, ≥ 0).
    pub kd: Vec<f64>,
    /// Actuator limits `|τ_i| ≤ torque_limits_i` [N or N·m] (> 0, `f64::INFINITY` for none).
    pub torque_limits: Vec<f64>,
}

impl PdConfig {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.torque_limits.len()
    }

    /// Checks lengths (all equal, ≥ 1) and ranges.
    pub fn validate(&self) -> Result<()> {
        let n = check_limits(&self.torque_limits)?;
        for (field, v) in [("kp", &self.kp), ("kd", &self.kd)] {
            check_len(field, n, v.len())?;
            check_non_negative(field, v)?;
        }
        Ok(())
    }
}

/// PD controller with the gravity of a nominal model `D`; holds every buffer it needs, so
/// [`Controller::step`] allocates nothing.
#[derive(Debug, Clone)]
pub struct PdGravity<D> {
    model: D,
    config: PdConfig,
}

impl<D: Dynamics> PdGravity<D> {
    /// A controller for `model` (whose [`Dynamics::gravity`] is compensated) with `config` of
    /// the same dof.
    pub fn new(model: D, config: PdConfig) -> Result<Self> {
        config.validate()?;
        check_len("config", model.dof(), config.dof())?;
        Ok(Self { model, config })
    }

    /// The nominal model.
    pub fn model(&self) -> &D {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &PdConfig {
        &self.config
    }
}

impl<D: Dynamics> Controller for PdGravity<D> {
    fn dof(&self) -> usize {
        self.config.dof()
    }

    /// Nothing to forget: the law has no memory.
    fn reset(&mut self) {}

    fn torque_limits(&self) -> &[f64] {
        &self.config.torque_limits
    }

    /// `ddq_ref` is checked but not used (the law has no feedforward).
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
        self.model.gravity(q, tau);
        let c = &self.config;
        for (i, t) in tau.iter_mut().enumerate() {
            *t += c.kp[i] * (q_ref[i] - q[i]) + c.kd[i] * (dq_ref[i] - dq[i]);
        }
        Ok(saturate(tau, &c.torque_limits))
    }
}
