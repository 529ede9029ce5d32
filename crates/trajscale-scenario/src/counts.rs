//! Whole-number settings (sample counts, substeps, seeds): read from an integer or an
//! integer-valued float (grids and search spaces give floats), and bounded where a user's number
//! sizes an allocation or a loop.

use crate::error::{KeyError, KeyResult};

pub use trajscale::presets::MAX_PATH_SAMPLES;
pub use trajscale::robot::multibody::MAX_CARTESIAN_SAMPLES;
/// Most integration steps of the plant per control tick.
pub const MAX_SUBSTEPS: usize = 1_000;

/// The core's readers of whole numbers (integers or integer-valued floats), under the names the
/// schema's `deserialize_with` use.
pub(crate) use trajscale::whole::{u64 as whole_u64, usize as whole, usize_opt as whole_opt};

/// Checks `lo <= v <= hi` for the count at `key`.
pub(crate) fn count(key: &str, v: usize, lo: usize, hi: usize) -> KeyResult<()> {
    if v < lo {
        Err(KeyError::new(key, format!("must be >= {lo}, got {v}")))
    } else if v > hi {
        Err(KeyError::new(key, format!("must be <= {hi}, got {v}")))
    } else {
        Ok(())
    }
}
