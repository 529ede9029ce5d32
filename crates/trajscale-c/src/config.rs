//! Plain-data configurations: policy, scaler and nearest-point settings, with their defaults.

use trajscale::{Boundary, Error, Mode, NearestConfig, Policy, RateMode, ScalerConfig, TimeScaler};

/// Which policy a `TsPolicy` holds: `TS_POLICY_SEMI_CONSTANT`, `TS_POLICY_HYPERBOLIC` or
/// `TS_POLICY_SPEED_AWARE`.
pub type TsPolicyKind = i32;
/// Eq. 19: three rate factors chosen by two error margins; parameters in `params.semi_constant`.
pub const TS_POLICY_SEMI_CONSTANT: TsPolicyKind = 0;
/// Eq. 21: rate factor `e_ok / e`, clamped; parameters in `params.hyperbolic`.
pub const TS_POLICY_HYPERBOLIC: TsPolicyKind = 1;
/// docs/speed-aware.md: the rate from a fit of the error against speed; parameters in
/// `params.speed_aware`.
pub const TS_POLICY_SPEED_AWARE: TsPolicyKind = 2;

/// How a factor changes the travel time at a check: `TS_MODE_TOTAL`, `TS_MODE_REMAINING` or
/// `TS_MODE_ABSOLUTE`.
pub type TsMode = i32;
/// Eq. 24 literally: `T_new = T_old / c` (the default, to reproduce the paper).
pub const TS_MODE_TOTAL: TsMode = 0;
/// Only the time still to go is scaled: `T_new − t_c = (T_old − t_c) / c`.
pub const TS_MODE_REMAINING: TsMode = 1;
/// The rate relative to nominal is the factor itself: `a_new = c`.
pub const TS_MODE_ABSOLUTE: TsMode = 2;

/// End conditions of a spline through waypoints: `TS_BOUNDARY_CLAMPED` or `TS_BOUNDARY_NATURAL`.
pub type TsBoundary = i32;
/// Zero velocity at both ends (rest to rest).
pub const TS_BOUNDARY_CLAMPED: TsBoundary = 0;
/// Zero acceleration at both ends.
pub const TS_BOUNDARY_NATURAL: TsBoundary = 1;

/// Parameters of the semi-constant policy (eq. 19): factor `speedup` if `e < e1`, `1` if
/// `e1 ≤ e < e2`, `slowdown` if `e ≥ e2`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TsSemiConstant {
    /// Lower error margin [%] (finite, ≥ 0).
    pub e1: f64,
    /// Upper error margin [%] (> e1).
    pub e2: f64,
    /// Rate factor for small errors [1] (finite, ≥ 1).
    pub speedup: f64,
    /// Rate factor for large errors [1] (in (0, 1]).
    pub slowdown: f64,
}

/// Parameters of the hyperbolic policy (eq. 21): factor `clamp(e_ok / e, min_factor, max_factor)`,
/// `max_factor` for `e = 0`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TsHyperbolic {
    /// Normal error [%] (finite, > 0).
    pub e_ok: f64,
    /// Smallest rate factor [1] (in (0, 1]).
    pub min_factor: f64,
    /// Largest rate factor [1] (finite, ≥ 1).
    pub max_factor: f64,
}

/// The parameters of a `TsPolicy`; the member read is the one its `kind` names.
#[repr(C)]
#[derive(Clone, Copy)]
pub union TsPolicyParams {
    /// Read when `kind == TS_POLICY_SEMI_CONSTANT`.
    pub semi_constant: TsSemiConstant,
    /// Read when `kind == TS_POLICY_HYPERBOLIC`.
    pub hyperbolic: TsHyperbolic,
    /// Read when `kind == TS_POLICY_SPEED_AWARE`.
    pub speed_aware: crate::speed_aware::TsSpeedAware,
}

/// Maps a tracking error to a rate factor `c` (`c > 1`: faster). A tagged union: `kind` says
/// which member of `params` holds the parameters. Build one with `ts_policy_semi_constant` or
/// `ts_policy_hyperbolic`. A non-finite error always gives the slowest factor.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct TsPolicy {
    /// `TS_POLICY_SEMI_CONSTANT` or `TS_POLICY_HYPERBOLIC`; any other value is an invalid config.
    pub kind: TsPolicyKind,
    /// The parameters, read according to `kind`.
    pub params: TsPolicyParams,
}

impl TsPolicy {
    fn to_core(self) -> Result<Policy, Error> {
        // SAFETY: every member is plain f64s, so any one may be read whatever was written.
        match self.kind {
            TS_POLICY_SEMI_CONSTANT => {
                let p = unsafe { self.params.semi_constant };
                Ok(Policy::SemiConstant { e1: p.e1, e2: p.e2, speedup: p.speedup, slowdown: p.slowdown })
            }
            TS_POLICY_HYPERBOLIC => {
                let p = unsafe { self.params.hyperbolic };
                Ok(Policy::Hyperbolic { e_ok: p.e_ok, min_factor: p.min_factor, max_factor: p.max_factor })
            }
            TS_POLICY_SPEED_AWARE => Ok(Policy::SpeedAware(unsafe { self.params.speed_aware }.into())),
            kind => Err(Error::InvalidConfig {
                field: "policy.kind",
                reason: format!(
                    "must be TS_POLICY_SEMI_CONSTANT (0), TS_POLICY_HYPERBOLIC (1) or TS_POLICY_SPEED_AWARE (2), got {kind}"
                ),
            }),
        }
    }
}

/// Configuration of a time scaler (mirrors `trajscale::ScalerConfig`). Start from
/// `ts_scaler_config_default` and change fields; it is validated when a scaler is built.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct TsScalerConfig {
    /// Original travel time `T_orig` [s] (finite, > 0). The tracking constructors ignore it and
    /// use their path's duration.
    pub duration: f64,
    /// Check period `T_check` [s] (finite, > 0): checks fire at `t = k·T_check`.
    pub t_check: f64,
    /// Error-to-factor policy.
    pub policy: TsPolicy,
    /// `TS_MODE_TOTAL` (default), `TS_MODE_REMAINING` or `TS_MODE_ABSOLUTE`.
    pub mode: TsMode,
    /// Check once at the first update (`t = 0`); the travel time may only grow there. Default false.
    pub initial_check: bool,
    /// Smallest rate `ds/dt` [1] (in (0, 1]; default 0.05).
    pub min_rate: f64,
    /// Largest rate `ds/dt` [1] (finite, ≥ 1; default 4.0).
    pub max_rate: f64,
    /// Largest `|d²s/dt²|` [1/s] while the rate ramps to a new value after a check. Exactly 0
    /// means none (the default): the rate jumps. Otherwise finite and > 0; NaN, infinite or
    /// negative values are an invalid config.
    pub rate_slew: f64,
    /// Largest rate acceleration `|s̈|` [1/s] of the governed, jerk-limited rate
    /// (docs/smooth-scaling.md): the rate starts at rest and moves to each check's decision (times
    /// the override, below the caps) along the time-optimal profile. Exactly 0 together with
    /// `rate_jerk` = 0 means none (the default: the paper's map); otherwise both finite and > 0,
    /// and `rate_slew` 0.
    pub rate_accel: f64,
    /// Largest rate jerk `|s⃛|` [1/s²] of the governed rate; 0 with `rate_accel` = 0: none.
    pub rate_jerk: f64,
    /// A deadline [s] of clock time for the whole motion (from `t = 0`): the rate's floor rises
    /// so that it ends by then, within `max_rate`. Exactly 0 means none (the default);
    /// otherwise finite, > 0 and at least `duration / max_rate`.
    pub max_duration: f64,
}

impl TsScalerConfig {
    /// The core's configuration; only the C enums are checked here, the ranges are checked when
    /// the scaler is built (after the tracking constructors put in their path's duration).
    pub(crate) fn to_core(self) -> Result<ScalerConfig, Error> {
        let mode = match self.mode {
            TS_MODE_TOTAL => Mode::Total,
            TS_MODE_REMAINING => Mode::Remaining,
            TS_MODE_ABSOLUTE => Mode::Absolute,
            mode => {
                return Err(Error::InvalidConfig {
                    field: "mode",
                    reason: format!("must be TS_MODE_TOTAL, TS_MODE_REMAINING or TS_MODE_ABSOLUTE (0-2), got {mode}"),
                })
            }
        };
        let given = |v: f64| (v != 0.0).then_some(v);
        Ok(ScalerConfig {
            mode,
            initial_check: self.initial_check,
            min_rate: self.min_rate,
            max_rate: self.max_rate,
            rate: RateMode::from_keys(given(self.rate_slew), given(self.rate_accel), given(self.rate_jerk))?,
            max_duration: given(self.max_duration),
            ..ScalerConfig::new(self.duration, self.t_check, self.policy.to_core()?)
        })
    }

    /// Builds the time scaler (governed if rate limits are set); `duration` replaces the config's.
    pub(crate) fn time_scaler(&self, duration: Option<f64>) -> Result<TimeScaler, Error> {
        let mut cfg = self.to_core()?;
        cfg.duration = duration.unwrap_or(cfg.duration);
        TimeScaler::new(cfg)
    }
}

/// Settings of the nearest-point modification (Section V-C) of a tracking scaler: at each check
/// the reference moves to the path point nearest to the measured joints, searched over
/// `[s_c − back, s_c + ahead]`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TsNearestConfig {
    /// Turn the modification on (default false: the other fields are then ignored).
    pub enabled: bool,
    /// How far back of `s_c` the search may go [s] (finite, ≥ 0; default 0: never steps back).
    pub back: f64,
    /// How far ahead of `s_c` the search may go [s] (≥ 0; default INFINITY: the rest of the path).
    pub ahead: f64,
    /// Grid samples over the path (≥ 2; default 1000).
    pub samples: usize,
}

impl TsNearestConfig {
    pub(crate) fn to_core(self) -> Result<Option<NearestConfig>, Error> {
        if !self.enabled {
            return Ok(None);
        }
        let cfg = NearestConfig { back: self.back, ahead: self.ahead, samples: self.samples };
        cfg.validate()?;
        Ok(Some(cfg))
    }
}

pub(crate) fn to_boundary(b: TsBoundary) -> Result<Boundary, Error> {
    match b {
        TS_BOUNDARY_CLAMPED => Ok(Boundary::Clamped),
        TS_BOUNDARY_NATURAL => Ok(Boundary::Natural),
        b => Err(Error::InvalidConfig {
            field: "boundary",
            reason: format!("must be TS_BOUNDARY_CLAMPED (0) or TS_BOUNDARY_NATURAL (1), got {b}"),
        }),
    }
}

/// A semi-constant policy (eq. 19) with margins `e1 < e2` [%] and rate factors `speedup ≥ 1`,
/// `slowdown` in (0, 1]; the paper's simulations use (0.5, 10, 1.05, 0.77). Not validated here.
#[no_mangle]
pub extern "C" fn ts_policy_semi_constant(e1: f64, e2: f64, speedup: f64, slowdown: f64) -> TsPolicy {
    TsPolicy {
        kind: TS_POLICY_SEMI_CONSTANT,
        params: TsPolicyParams { semi_constant: TsSemiConstant { e1, e2, speedup, slowdown } },
    }
}

/// A hyperbolic policy (eq. 21) with normal error `e_ok > 0` [%] and factor bounds
/// `0 < min_factor ≤ 1 ≤ max_factor`. Not validated here.
#[no_mangle]
pub extern "C" fn ts_policy_hyperbolic(e_ok: f64, min_factor: f64, max_factor: f64) -> TsPolicy {
    TsPolicy {
        kind: TS_POLICY_HYPERBOLIC,
        params: TsPolicyParams { hyperbolic: TsHyperbolic { e_ok, min_factor, max_factor } },
    }
}

/// The core's defaults (`trajscale::ScalerConfig`) around `duration` [s], `t_check` [s] and
/// `policy`: mode total, no initial check, rates in [0.05, 4.0], no rate slew (0), no rate
/// limits (0, 0), no deadline (0). Not validated here.
#[no_mangle]
pub extern "C" fn ts_scaler_config_default(duration: f64, t_check: f64, policy: TsPolicy) -> TsScalerConfig {
    // Exhaustive: a field added to the core's `ScalerConfig` fails to compile here until the
    // mirror has it too.
    let ScalerConfig {
        duration: _, // an argument
        t_check: _,  // an argument
        policy: _,   // an argument
        nearest: _,  // `TsNearestConfig`, an argument of the tracking constructors
        mode,
        initial_check,
        min_rate,
        max_rate,
        rate,
        max_duration,
    } = ScalerConfig::default();
    let (rate_slew, rate_accel, rate_jerk) = rate.keys();
    TsScalerConfig {
        duration,
        t_check,
        policy,
        mode: mode_code(mode),
        initial_check,
        min_rate,
        max_rate,
        rate_slew: rate_slew.unwrap_or(0.0),
        rate_accel: rate_accel.unwrap_or(0.0),
        rate_jerk: rate_jerk.unwrap_or(0.0),
        max_duration: max_duration.unwrap_or(0.0),
    }
}

fn mode_code(mode: Mode) -> TsMode {
    match mode {
        Mode::Total => TS_MODE_TOTAL,
        Mode::Remaining => TS_MODE_REMAINING,
        Mode::Absolute => TS_MODE_ABSOLUTE,
    }
}

/// The nearest-point modification turned off, with the core's defaults in the other fields
/// (back 0, ahead INFINITY, 1000 samples): set `enabled = true` to use them.
#[no_mangle]
pub extern "C" fn ts_nearest_config_default() -> TsNearestConfig {
    let d = NearestConfig::default();
    TsNearestConfig { enabled: false, back: d.back, ahead: d.ahead, samples: d.samples }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The C default, field by field, against the core's default in its serde form: a key of
    /// the core without a field here (or a different default) fails.
    #[test]
    fn the_default_mirrors_every_key_of_the_core() {
        let c = ts_scaler_config_default(10.0, 0.5, ts_policy_semi_constant(0.5, 10.0, 1.05, 0.77));
        let keys = serde_json::to_value(ScalerConfig::default()).unwrap();
        let none = |v: f64| if v == 0.0 { serde_json::Value::Null } else { v.into() };
        let mode = serde_json::to_value(c.to_core().unwrap().mode).unwrap();
        let n = ts_nearest_config_default();
        let nearest = serde_json::to_value(NearestConfig { back: n.back, ahead: n.ahead, samples: n.samples }).unwrap();
        for (key, default) in keys.as_object().unwrap() {
            let mirrored: serde_json::Value = match key.as_str() {
                "t_check" | "policy" => continue, // arguments of ts_scaler_config_default
                "mode" => mode.clone(),
                "initial_check" => c.initial_check.into(),
                "min_rate" => c.min_rate.into(),
                "max_rate" => c.max_rate.into(),
                "rate_slew" => none(c.rate_slew),
                "rate_accel" => none(c.rate_accel),
                "rate_jerk" => none(c.rate_jerk),
                "max_duration" => none(c.max_duration),
                "nearest" => nearest.clone(),
                other => panic!("TsScalerConfig has no field for the core's key `{other}`"),
            };
            assert_eq!(&mirrored, default, "{key}");
        }
        let expected =
            ScalerConfig::new(10.0, 0.5, Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 });
        assert_eq!(c.to_core().unwrap(), expected);
        assert!(ts_nearest_config_default().to_core().unwrap().is_none());
    }

    #[test]
    fn enum_fields_out_of_range_are_invalid_configs() {
        let mut c = ts_scaler_config_default(1.0, 0.1, ts_policy_hyperbolic(5.0, 0.5, 2.0));
        c.mode = 3;
        assert_eq!(c.to_core().unwrap_err().field(), "mode");
        c.mode = TS_MODE_ABSOLUTE;
        c.policy.kind = -1;
        assert_eq!(c.to_core().unwrap_err().field(), "policy.kind");
        assert_eq!(to_boundary(2).unwrap_err().field(), "boundary");
    }

    #[test]
    fn rate_slew_zero_is_none_and_nan_is_rejected() {
        let mut c = ts_scaler_config_default(1.0, 0.1, ts_policy_hyperbolic(5.0, 0.5, 2.0));
        assert_eq!(c.to_core().unwrap().rate, RateMode::Jump);
        c.rate_slew = 2.0;
        assert_eq!(c.to_core().unwrap().rate, RateMode::Slew { rate: 2.0 });
        c.rate_slew = f64::NAN;
        assert_eq!(c.to_core().unwrap().validate().unwrap_err().field(), "rate_slew");
        c.rate_slew = -1.0;
        assert_eq!(c.to_core().unwrap().validate().unwrap_err().field(), "rate_slew");
    }

    #[test]
    fn rate_limits_zero_is_none_and_half_set_is_rejected() {
        let mut c = ts_scaler_config_default(1.0, 0.1, ts_policy_hyperbolic(5.0, 0.5, 2.0));
        assert!(c.time_scaler(None).unwrap().rate_limits().is_none());
        c.rate_accel = 2.0;
        assert_eq!(c.time_scaler(None).unwrap_err().field(), "rate_jerk");
        c.rate_jerk = 20.0;
        assert_eq!(
            c.time_scaler(None).unwrap().rate_limits(),
            Some(trajscale::RateLimits { rate_accel: 2.0, rate_jerk: 20.0 })
        );
        c.rate_slew = 1.0;
        assert_eq!(c.time_scaler(None).unwrap_err().field(), "rate_slew");
    }
}
