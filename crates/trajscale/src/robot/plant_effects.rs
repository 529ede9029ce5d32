//! What a real plant adds to a rigid-body model: joint friction (viscous and smoothed Coulomb)
//! and rotor inertia (armature), so that the simulated plant and the controller's nominal model
//! differ in exactly the ways the user chooses.

use super::Dynamics;
use crate::error::{check_non_negative, check_positive, Error, Result};

/// Per-joint plant effects; each list is empty (none) or has `len = dof`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantEffectsConfig {
    /// Viscous friction `b` [N·m·s/rad or N·s/m] (≥ 0): torque `b·q̇`.
    pub viscous: Vec<f64>,
    /// Coulomb friction `f_c` [N·m or N] (≥ 0): torque `f_c·tanh(q̇ / smoothing)`.
    pub coulomb: Vec<f64>,
    /// Velocity over which the Coulomb friction changes sign [rad/s or m/s] (> 0).
    pub smoothing: f64,
    /// Rotor inertia reflected to the joint [kg·m² or kg] (≥ 0), added to `M`'s diagonal.
    pub armature: Vec<f64>,
}

impl Default for PlantEffectsConfig {
    fn default() -> Self {
        Self { viscous: Vec::new(), coulomb: Vec::new(), smoothing: 0.01, armature: Vec::new() }
    }
}

/// A model with friction and armature added: `M' = M + diag(armature)`,
/// `h' = h + b·q̇ + f_c·tanh(q̇ / ε)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantEffects<D: Dynamics> {
    model: D,
    viscous: Vec<f64>,
    coulomb: Vec<f64>,
    smoothing: f64,
    armature: Vec<f64>,
}

/// `values` (empty: zeros) as `len = dof`, each ≥ 0.
fn per_joint(field: &'static str, values: &[f64], dof: usize) -> Result<Vec<f64>> {
    check_non_negative(field, values)?;
    match values.len() {
        0 => Ok(vec![0.0; dof]),
        n if n == dof => Ok(values.to_vec()),
        n => Err(Error::SizeMismatch { field, expected: dof, got: n }),
    }
}

impl<D: Dynamics> PlantEffects<D> {
    /// Wraps `model` with the effects of `config`.
    pub fn new(model: D, config: &PlantEffectsConfig) -> Result<Self> {
        let n = model.dof();
        check_positive("plant.friction.smoothing", config.smoothing)?;
        Ok(Self {
            viscous: per_joint("plant.friction.viscous", &config.viscous, n)?,
            coulomb: per_joint("plant.friction.coulomb", &config.coulomb, n)?,
            smoothing: config.smoothing,
            armature: per_joint("plant.armature", &config.armature, n)?,
            model,
        })
    }

    /// The rigid-body model underneath.
    pub fn model(&self) -> &D {
        &self.model
    }

    /// Adds the friction torques at `dq` to `out`.
    fn add_friction(&self, dq: &[f64], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o += self.viscous[k] * dq[k] + self.coulomb[k] * (dq[k] / self.smoothing).tanh();
        }
    }

    fn add_armature(&self, mass: &mut [f64]) {
        let n = self.armature.len();
        for (k, a) in self.armature.iter().enumerate() {
            mass[k * n + k] += a;
        }
    }
}

impl<D: Dynamics> Dynamics for PlantEffects<D> {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn mass_matrix(&self, q: &[f64], out: &mut [f64]) {
        self.model.mass_matrix(q, out);
        self.add_armature(out);
    }

    fn bias(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        self.model.bias(q, dq, out);
        self.add_friction(dq, out);
    }

    fn mass_and_bias(&self, q: &[f64], dq: &[f64], mass: &mut [f64], bias: &mut [f64]) {
        self.model.mass_and_bias(q, dq, mass, bias);
        self.add_armature(mass);
        self.add_friction(dq, bias);
    }

    /// The model's, plus the friction and the armature's `a·q̈`.
    fn torque(&self, q: &[f64], dq: &[f64], ddq: &[f64], mass: &mut [f64], tau: &mut [f64]) {
        self.model.torque(q, dq, ddq, mass, tau);
        self.add_friction(dq, tau);
        for ((t, a), dd) in tau.iter_mut().zip(&self.armature).zip(ddq) {
            *t += a * dd;
        }
    }

    /// The model's, with the friction moved to the torque and the armature to the shift.
    fn shifted_accelerations(
        &self,
        q: &[f64],
        dq: &[f64],
        tau: &mut [f64],
        shift: &mut [f64],
        mass: &mut [f64],
        ddq: &mut [f64],
    ) -> bool {
        for (k, (t, s)) in tau.iter_mut().zip(shift.iter_mut()).enumerate() {
            *t -= self.viscous[k] * dq[k] + self.coulomb[k] * (dq[k] / self.smoothing).tanh();
            *s += self.armature[k];
        }
        self.model.shifted_accelerations(q, dq, tau, shift, mass, ddq)
    }

    /// Friction vanishes at rest: the model's static torque.
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        self.model.gravity(q, out);
    }

    /// The model's linear part plus the friction, which is odd in `q̇` (the smoothed Coulomb
    /// term is counted here too, so that `h = quadratic + velocity_linear + h(q, 0)` holds).
    fn velocity_linear(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        self.model.velocity_linear(q, dq, out);
        self.add_friction(dq, out);
    }

    /// The model's own damping plus `b + (f_c / ε)·sech²(q̇ / ε)`, the friction's slope (largest,
    /// `b + f_c / ε`, at rest).
    fn joint_damping(&self, dq: &[f64], out: &mut [f64]) {
        self.model.joint_damping(dq, out);
        for (k, o) in out.iter_mut().enumerate() {
            let sech = 1.0 / (dq[k] / self.smoothing).cosh();
            *o += self.viscous[k] + self.coulomb[k] / self.smoothing * sech * sech;
        }
    }
}
