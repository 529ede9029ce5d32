//! Faults the plant and its sensors may have: seeded measurement noise, a sensor dropout and a
//! payload change (the latter is a [`super::Plant`] with an `after` model).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A payload that changes mid-motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayloadChange {
    /// Clock time of the change [s].
    pub t: f64,
    /// Payload mass from then on [kg].
    pub payload: f64,
}

/// Sensor faults of a run (the default: none).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Faults {
    /// Standard deviation of white Gaussian noise on each measured joint position and
    /// velocity [m, rad, m/s, rad/s] (0: none).
    pub noise_std: f64,
    /// Seed of the noise (runs with the same seed are identical).
    pub seed: u64,
    /// Clock interval `[from, to)` [s] in which every reading is NaN (a failed sensor).
    pub dropout: Option<[f64; 2]>,
}

/// Produces the measured state from the true one.
#[derive(Debug, Clone)]
pub(crate) struct Sensor {
    faults: Faults,
    rng: ChaCha8Rng,
    normal: Option<Normal<f64>>,
}

impl Sensor {
    pub(crate) fn new(faults: Faults) -> Self {
        let normal = (faults.noise_std > 0.0).then(|| Normal::new(0.0, faults.noise_std).ok()).flatten();
        Self { rng: ChaCha8Rng::seed_from_u64(faults.seed), normal, faults }
    }

    /// Writes the measurement of `(q, dq)` at clock time `t` [s].
    pub(crate) fn read(&mut self, t: f64, q: &[f64], dq: &[f64], q_out: &mut [f64], dq_out: &mut [f64]) {
        if let Some([from, to]) = self.faults.dropout {
            if t >= from && t < to {
                q_out.fill(f64::NAN);
                dq_out.fill(f64::NAN);
                return;
            }
        }
        q_out.copy_from_slice(q);
        dq_out.copy_from_slice(dq);
        if let Some(normal) = self.normal {
            for v in q_out.iter_mut().chain(dq_out.iter_mut()) {
                *v += normal.sample(&mut self.rng);
            }
        }
    }
}
