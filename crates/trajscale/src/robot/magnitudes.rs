//! Bounds on the magnitudes a model accepts, so that finite inputs give finite outputs: a mass of
//! 1e308 kg or a velocity of 1e200 rad/s is finite but its products overflow `f64`. Far beyond
//! any robot, far within `f64`: with every input inside them, each Newton–Euler term (mass ×
//! velocity² × length) stays below 1e30, so that sums over any number of bodies stay finite.

use crate::error::{check_finite, Error, Result};

/// Largest mass of a link or payload [kg].
pub const MAX_MASS: f64 = 1e9;
/// Largest entry of a link's rotational inertia [kg·m²].
pub const MAX_INERTIA: f64 = 1e9;
/// Largest coordinate of an origin, offset or link length [m].
pub const MAX_LENGTH: f64 = 1e4;
/// Largest joint position [rad or m] and velocity [rad/s or m/s].
pub const MAX_STATE: f64 = 1e6;
/// Largest joint acceleration [rad/s² or m/s²] and generalized force [N·m or N].
pub const MAX_EFFORT: f64 = 1e12;

/// Fails naming `field` and the index unless every value is finite with `|v| ≤ max`.
pub(crate) fn check_magnitude(field: &'static str, values: &[f64], max: f64) -> Result<()> {
    check_finite(field, values)?;
    match values.iter().position(|v| v.abs() > max) {
        Some(i) => Err(Error::invalid(field, format!("[{i}] = {:e} is beyond ±{max:e}", values[i]))),
        None => Ok(()),
    }
}

/// Fails naming the model's inputs when a computed `out` is not finite (the model's own
/// parameters or the inputs together overflow).
pub(crate) fn check_result(field: &'static str, out: &[f64]) -> Result<()> {
    if out.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(field, "the result overflows at these inputs (too large for the model)"))
    }
}
