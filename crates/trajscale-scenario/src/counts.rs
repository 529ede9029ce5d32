//! Whole-number settings (sample counts, substeps, seeds): read from an integer or an
//! integer-valued float (grids and search spaces give floats), and bounded where a user's number
//! sizes an allocation or a loop.

use serde::de::{self, Deserializer, Visitor};

use crate::error::{KeyError, KeyResult};

pub use trajscale::presets::MAX_PATH_SAMPLES;
pub use trajscale::robot::multibody::MAX_CARTESIAN_SAMPLES;
/// Most integration steps of the plant per control tick.
pub const MAX_SUBSTEPS: usize = 1_000;

/// Largest whole number a float holds exactly (2^53).
const EXACT: f64 = 9_007_199_254_740_992.0;

struct Whole;

impl Visitor<'_> for Whole {
    type Value = u64;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a whole number >= 0")
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
        Ok(v)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
        u64::try_from(v).map_err(|_| E::custom(format!("must be a whole number >= 0, got {v}")))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<u64, E> {
        if v.is_finite() && v.fract() == 0.0 && (0.0..=EXACT).contains(&v) {
            Ok(v as u64)
        } else {
            Err(E::custom(format!("must be a whole number >= 0 (at most 2^53), got {v}")))
        }
    }
}

/// A `u64` from an integer or an integer-valued float.
pub(crate) fn whole_u64<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    d.deserialize_any(Whole)
}

/// A `usize` from an integer or an integer-valued float.
pub(crate) fn whole<'de, D: Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    let v = d.deserialize_any(Whole)?;
    usize::try_from(v).map_err(|_| de::Error::custom(format!("{v} is too large")))
}

/// An optional `usize` from an integer or an integer-valued float.
pub(crate) fn whole_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<usize>, D::Error> {
    whole(d).map(Some)
}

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
