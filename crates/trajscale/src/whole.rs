//! Whole-number settings (sample counts, steps, seeds) read by serde from an integer or from an
//! integer-valued float, as sweep grids and tuning spaces give them: the one reader of every
//! integer field of the core's and the scenario's configuration types.

use serde::de::{self, Deserializer, Visitor};

/// Largest whole number an `f64` holds exactly (2⁵³).
pub const MAX_EXACT: f64 = 9_007_199_254_740_992.0;

/// `v` as a whole number if it is one (finite, no fraction, in `0..=2⁵³`).
pub fn of_f64(v: f64) -> Option<u64> {
    (v.is_finite() && v.fract() == 0.0 && (0.0..=MAX_EXACT).contains(&v)).then_some(v as u64)
}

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
        let shown = if v != 0.0 && !(1e-4..1e16).contains(&v.abs()) { format!("{v:e}") } else { v.to_string() };
        of_f64(v).ok_or_else(|| E::custom(format!("must be a whole number >= 0 (at most 2^53), got {shown}")))
    }
}

/// A `u64` from an integer or an integer-valued float (`#[serde(deserialize_with = ...)]`).
pub fn u64<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    d.deserialize_any(Whole)
}

/// A `usize` from an integer or an integer-valued float (`#[serde(deserialize_with = ...)]`).
pub fn usize<'de, D: Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    let v = u64(d)?;
    usize::try_from(v).map_err(|_| de::Error::custom(format!("must be at most {}, got {v}", usize::MAX)))
}

/// An optional `usize` (present: as [`usize`]) for a field with `#[serde(default)]`.
pub fn usize_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<usize>, D::Error> {
    usize(d).map(Some)
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    #[derive(Deserialize)]
    struct Count {
        #[serde(deserialize_with = "super::usize")]
        n: usize,
    }

    fn n(json: &str) -> Result<usize, String> {
        serde_json::from_str::<Count>(&format!("{{\"n\": {json}}}")).map(|c| c.n).map_err(|e| e.to_string())
    }

    #[test]
    fn integers_and_integer_valued_floats_are_read() {
        assert_eq!(n("200"), Ok(200));
        assert_eq!(n("200.0"), Ok(200));
        assert_eq!(n("2e3"), Ok(2000));
        assert_eq!(n("0.0"), Ok(0));
        assert_eq!(n("9007199254740992.0"), Ok(1 << 53));
    }

    #[test]
    fn fractions_negatives_and_other_types_are_refused() {
        for bad in ["200.5", "-1", "-1.0", "1e300", "\"200\"", "true", "null"] {
            let err = n(bad).expect_err(bad);
            assert!(err.contains("whole number"), "{bad}: {err}");
        }
        assert!(n("200.5").unwrap_err().contains("got 200.5"));
        assert!(n("1e300").unwrap_err().ends_with("got 1e300 at line 1 column 11"), "{}", n("1e300").unwrap_err());
    }
}
