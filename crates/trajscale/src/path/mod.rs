//! Paths: the fixed geometry `θ(s)`, `θ'(s)`, `θ''(s)` over original time `s ∈ [0, T_orig]`.

mod piecewise;

pub use piecewise::{Boundary, PiecewisePath};

use crate::error::{check_len, Result};

/// A path of fixed geometry, parameterized by original time `s` [s].
///
/// Implementations must be cheap to evaluate, allocate nothing in [`Path::eval`], and clamp `s`
/// to `[0, duration]` so that the reference holds the end points.
pub trait Path {
    /// Number of joints.
    fn dof(&self) -> usize;
    /// Original travel time `T_orig` [s].
    fn duration(&self) -> f64;
    /// Writes `θ(s)`, `θ'(s)` [unit/s] and `θ''(s)` [unit/s²] (each `len = dof`). `s` is clamped to
    /// `[0, duration]`. Buffers of the wrong length are filled as far as they reach, never a panic;
    /// use [`Path::evaluate`] for a checked call.
    fn eval(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]);

    /// [`Path::eval`] with the buffer lengths checked.
    fn evaluate(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) -> Result<()> {
        check_len("q", self.dof(), q.len())?;
        check_len("dq", self.dof(), dq.len())?;
        check_len("ddq", self.dof(), ddq.len())?;
        self.eval(s, q, dq, ddq);
        Ok(())
    }
}

impl<P: Path + ?Sized> Path for Box<P> {
    fn dof(&self) -> usize {
        (**self).dof()
    }
    fn duration(&self) -> f64 {
        (**self).duration()
    }
    fn eval(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        (**self).eval(s, q, dq, ddq)
    }
}
