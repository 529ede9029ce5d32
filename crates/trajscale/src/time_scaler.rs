//! The time map `s = a·t + b` (eq. 23), its policies and modes, and the periodic check
//! (Section V, eqs. 24-29), exactly as `docs/algorithm.md` decides.

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, Error, Result, Status};
use crate::governor::{Governor, GovernorState, Hold, Progress, RateLimits, SpeedCaps, SpeedFactorUnit, StopReport};
use crate::nearest::NearestConfig;
use crate::speed_aware::{PathSpeed, SpeedAware, SpeedAwareState, SpeedEstimate, SpeedFit};

/// A check instant closer than this to `k·T_check` [s] counts as reached (floating-point slack).
pub const CHECK_SLACK: f64 = 1e-9;

/// Relative difference [1] below which a new target rate counts as the current one (rate_slew).
const RATE_SNAP: f64 = 1e-9;

/// Slack [s, relative to `max(max_duration, 1)`] of the deadline's comparisons: the closed-form
/// profiles round to about 1e-8 s near their degenerate branches (a square root of a rounding
/// error), far below any control tick.
const DEADLINE_SLACK: f64 = 1e-6;

/// Halvings of the rate interval when a check searches the smallest rate meeting the deadline.
const DEADLINE_BISECTIONS: usize = 60;

/// The defaults of every configuration field, in one place (serde and `Default` read them).
mod defaults {
    pub fn e1() -> f64 {
        0.5
    }
    pub fn e2() -> f64 {
        10.0
    }
    pub fn speedup() -> f64 {
        1.05
    }
    pub fn slowdown() -> f64 {
        0.77
    }
    pub fn e_ok() -> f64 {
        2.0
    }
    pub fn min_factor() -> f64 {
        0.5
    }
    pub fn max_factor() -> f64 {
        1.5
    }
}

/// Maps a tracking error to a *rate* factor `c` (`c > 1`: faster). In files a table tagged by
/// `kind` (`"semi_constant"` or `"hyperbolic"`), each parameter defaulted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Policy {
    /// Eq. 19: `speedup` if `e < e1`, `1` if `e1 ≤ e < e2`, `slowdown` if `e ≥ e2`.
    SemiConstant {
        /// Lower error margin [error unit, e.g. %] (default 0.5).
        #[serde(default = "defaults::e1")]
        e1: f64,
        /// Upper error margin [error unit] (default 10).
        #[serde(default = "defaults::e2")]
        e2: f64,
        /// Rate factor for small errors (≥ 1; default 1.05).
        #[serde(default = "defaults::speedup")]
        speedup: f64,
        /// Rate factor for large errors (in (0, 1]; default 0.77).
        #[serde(default = "defaults::slowdown")]
        slowdown: f64,
    },
    /// Eq. 21: `c = clamp(e_ok / e, min_factor, max_factor)`; `e = 0` gives `max_factor`.
    Hyperbolic {
        /// Normal error [error unit] (> 0; default 2).
        #[serde(default = "defaults::e_ok")]
        e_ok: f64,
        /// Smallest factor (in (0, 1]; default 0.5).
        #[serde(default = "defaults::min_factor")]
        min_factor: f64,
        /// Largest factor (≥ 1; default 1.5).
        #[serde(default = "defaults::max_factor")]
        max_factor: f64,
    },
    /// `docs/speed-aware.md`: the rate (not a factor: the mode does not apply) at which a fit of
    /// the error against the reference's speed predicts its speed-dependent part on budget.
    SpeedAware(SpeedAware),
}

impl Default for Policy {
    /// The paper's semi-constant policy of simulation 2: (0.5, 10, 1.05, 0.77).
    fn default() -> Self {
        Self::semi_constant()
    }
}

impl Policy {
    /// The semi-constant policy with every parameter at its default.
    pub fn semi_constant() -> Self {
        let (e1, e2) = (defaults::e1(), defaults::e2());
        Policy::SemiConstant { e1, e2, speedup: defaults::speedup(), slowdown: defaults::slowdown() }
    }

    /// The hyperbolic policy with every parameter at its default.
    pub fn hyperbolic() -> Self {
        Policy::Hyperbolic {
            e_ok: defaults::e_ok(),
            min_factor: defaults::min_factor(),
            max_factor: defaults::max_factor(),
        }
    }

    /// Every kind of policy, each with its default parameters.
    pub fn every_kind() -> [Policy; 3] {
        [Self::semi_constant(), Self::hyperbolic(), Policy::SpeedAware(SpeedAware::default())]
    }

    /// The policy's name as files write its `kind`.
    pub fn kind(&self) -> &'static str {
        match self {
            Policy::SemiConstant { .. } => "semi_constant",
            Policy::Hyperbolic { .. } => "hyperbolic",
            Policy::SpeedAware(_) => "speed_aware",
        }
    }

    /// The rate factor for error `e` (≥ 0). A non-finite error is a failed sensor: the slowest
    /// factor. A negative error is taken by its magnitude. The speed-aware policy's rate depends
    /// on its fit, which the scaler holds: here it gives 1, or the slowest for a failed sensor.
    pub fn factor(&self, e: f64) -> f64 {
        if !e.is_finite() {
            return self.slowest();
        }
        let e = e.abs();
        match *self {
            Policy::SemiConstant { e1, e2, speedup, slowdown } => {
                if e < e1 {
                    speedup
                } else if e < e2 {
                    1.0
                } else {
                    slowdown
                }
            }
            Policy::Hyperbolic { e_ok, min_factor, max_factor } => {
                if e == 0.0 {
                    max_factor
                } else {
                    (e_ok / e).clamp(min_factor, max_factor)
                }
            }
            Policy::SpeedAware(_) => 1.0,
        }
    }

    /// The slowest factor the policy can give.
    pub fn slowest(&self) -> f64 {
        match *self {
            Policy::SemiConstant { slowdown, .. } => slowdown,
            Policy::Hyperbolic { min_factor, .. } => min_factor,
            // Clamped to the scaler's `min_rate`.
            Policy::SpeedAware(_) => 0.0,
        }
    }

    /// Checks the policy's ranges; the error names the field.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Policy::SemiConstant { e1, e2, speedup, slowdown } => {
                if !(e1 >= 0.0 && e1.is_finite()) {
                    return Err(Error::invalid("e1", format!("must be finite and >= 0, got {e1}")));
                }
                if !(e2 > e1) {
                    return Err(Error::invalid("e2", format!("must be > e1 = {e1}, got {e2}")));
                }
                if !(speedup >= 1.0 && speedup.is_finite()) {
                    return Err(Error::invalid("speedup", format!("must be finite and >= 1, got {speedup}")));
                }
                if !(slowdown > 0.0 && slowdown <= 1.0) {
                    return Err(Error::invalid("slowdown", format!("must be in (0, 1], got {slowdown}")));
                }
            }
            Policy::Hyperbolic { e_ok, min_factor, max_factor } => {
                check_positive("e_ok", e_ok)?;
                if !(min_factor > 0.0 && min_factor <= 1.0) {
                    return Err(Error::invalid("min_factor", format!("must be in (0, 1], got {min_factor}")));
                }
                if !(max_factor >= 1.0 && max_factor.is_finite()) {
                    return Err(Error::invalid("max_factor", format!("must be finite and >= 1, got {max_factor}")));
                }
            }
            Policy::SpeedAware(p) => p.validate()?,
        }
        Ok(())
    }
}

/// How a factor `c` changes the travel time at a check (in files `"total"`, `"remaining"` or
/// `"absolute"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Eq. 24 literally: `T_new = T_old / c`.
    #[default]
    Total,
    /// Only the time still to go is scaled: `T_new − t_c = (T_old − t_c) / c`.
    Remaining,
    /// `a_new = c`: the rate relative to nominal is the factor itself.
    Absolute,
}

impl Mode {
    /// Parses `"total"`, `"remaining"` or `"absolute"`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "total" => Ok(Mode::Total),
            "remaining" => Ok(Mode::Remaining),
            "absolute" => Ok(Mode::Absolute),
            _ => Err(Error::invalid("mode", format!("must be total, remaining or absolute, got {name:?}"))),
        }
    }

    /// The mode's name as [`Mode::parse`] reads it.
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Total => "total",
            Mode::Remaining => "remaining",
            Mode::Absolute => "absolute",
        }
    }
}

/// How the rate moves to a check's new value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RateMode {
    /// The rate jumps (the paper's map, eq. 23).
    #[default]
    Jump,
    /// The rate ramps to its new value with `|s̈| ≤ rate` [1/s] (key `rate_slew`).
    Slew {
        /// The ramp's `|s̈|` [1/s] (finite, > 0).
        rate: f64,
    },
    /// The governed, jerk-limited rate (`docs/smooth-scaling.md`; keys `rate_accel`, `rate_jerk`):
    /// it starts at rest and follows each decision (times the override, below the caps).
    Governed(RateLimits),
}

impl RateMode {
    /// The rate limits of the governed rate.
    pub fn limits(&self) -> Option<RateLimits> {
        match *self {
            RateMode::Governed(limits) => Some(limits),
            _ => None,
        }
    }

    /// The slew's `|s̈|` bound [1/s].
    pub fn slew(&self) -> Option<f64> {
        match *self {
            RateMode::Slew { rate } => Some(rate),
            _ => None,
        }
    }

    /// The mode from the file keys `rate_slew`, `rate_accel` and `rate_jerk` (each optional).
    pub fn from_keys(slew: Option<f64>, accel: Option<f64>, jerk: Option<f64>) -> Result<Self> {
        match (slew, accel, jerk) {
            (None, None, None) => Ok(RateMode::Jump),
            (Some(rate), None, None) => Ok(RateMode::Slew { rate }),
            (None, Some(accel), Some(jerk)) => {
                Ok(RateMode::Governed(RateLimits { rate_accel: accel, rate_jerk: jerk }))
            }
            (Some(_), _, _) => {
                Err(Error::invalid("rate_slew", "cannot be combined with rate limits (rate_accel, rate_jerk)"))
            }
            (None, Some(_), None) => Err(Error::invalid("rate_jerk", "is needed with rate_accel (the governed rate)")),
            (None, None, Some(_)) => Err(Error::invalid("rate_accel", "is needed with rate_jerk (the governed rate)")),
        }
    }

    /// The file keys `(rate_slew, rate_accel, rate_jerk)`.
    pub fn keys(&self) -> (Option<f64>, Option<f64>, Option<f64>) {
        match *self {
            RateMode::Jump => (None, None, None),
            RateMode::Slew { rate } => (Some(rate), None, None),
            RateMode::Governed(l) => (None, Some(l.rate_accel), Some(l.rate_jerk)),
        }
    }

    fn validate(&self) -> Result<()> {
        match self {
            RateMode::Jump => Ok(()),
            RateMode::Slew { rate } => check_positive("rate_slew", *rate),
            RateMode::Governed(limits) => limits.validate(),
        }
    }
}

/// Configuration of a [`TimeScaler`] (the immutable model), data first: every field has its
/// default here (`Default`), and files, Python keywords and the C struct mirror it through its
/// serde form (a flat table: `t_check`, `policy`, `mode`, `initial_check`, `min_rate`,
/// `max_rate`, `rate_slew`, `rate_accel`, `rate_jerk`, `max_duration`, `nearest`; the duration
/// is not a key: it is the path's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ScalerKeys", into = "ScalerKeys")]
pub struct ScalerConfig {
    /// Original travel time `T_orig` [s] (default 1; callers give their path's).
    pub duration: f64,
    /// Check period `T_check` [s] (default 0.5).
    pub t_check: f64,
    /// Error-to-factor policy (default: semi-constant, the paper's parameters).
    pub policy: Policy,
    /// How the factor changes the travel time (default `total`).
    pub mode: Mode,
    /// Check once at the first update (`t = 0`); the travel time may only grow there.
    pub initial_check: bool,
    /// Smallest rate `ds/dt` [1] (in (0, 1]; default 0.05).
    pub min_rate: f64,
    /// Largest rate `ds/dt` [1] (≥ 1; default 4).
    pub max_rate: f64,
    /// How the rate moves to a new value (default: it jumps).
    pub rate: RateMode,
    /// A deadline [s] of clock time for the whole motion (from `t = 0`): the rate's floor rises
    /// so that the motion ends by then, `(T_orig − s)/(max_duration − t)`, within the rate limits
    /// (default: none).
    pub max_duration: Option<f64>,
    /// The nearest-point search, when a tracking scaler uses it (Section V-C).
    pub nearest: NearestConfig,
}

impl Default for ScalerConfig {
    fn default() -> Self {
        Self {
            duration: 1.0,
            t_check: 0.5,
            policy: Policy::default(),
            mode: Mode::Total,
            initial_check: false,
            min_rate: 0.05,
            max_rate: 4.0,
            rate: RateMode::Jump,
            max_duration: None,
            nearest: NearestConfig::default(),
        }
    }
}

/// The serde form of [`ScalerConfig`]: its keys, flat, with the defaults of `Default`.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct ScalerKeys {
    t_check: f64,
    policy: Policy,
    mode: Mode,
    initial_check: bool,
    min_rate: f64,
    max_rate: f64,
    rate_slew: Option<f64>,
    rate_accel: Option<f64>,
    rate_jerk: Option<f64>,
    max_duration: Option<f64>,
    nearest: NearestConfig,
}

impl Default for ScalerKeys {
    fn default() -> Self {
        ScalerConfig::default().into()
    }
}

impl From<ScalerConfig> for ScalerKeys {
    fn from(c: ScalerConfig) -> Self {
        let (rate_slew, rate_accel, rate_jerk) = c.rate.keys();
        let ScalerConfig {
            duration: _,
            t_check,
            policy,
            mode,
            initial_check,
            min_rate,
            max_rate,
            rate: _,
            max_duration,
            nearest,
        } = c;
        Self {
            t_check,
            policy,
            mode,
            initial_check,
            min_rate,
            max_rate,
            rate_slew,
            rate_accel,
            rate_jerk,
            max_duration,
            nearest,
        }
    }
}

impl TryFrom<ScalerKeys> for ScalerConfig {
    type Error = Error;
    fn try_from(k: ScalerKeys) -> Result<Self> {
        let ScalerKeys {
            t_check,
            policy,
            mode,
            initial_check,
            min_rate,
            max_rate,
            rate_slew,
            rate_accel,
            rate_jerk,
            max_duration,
            nearest,
        } = k;
        let rate = RateMode::from_keys(rate_slew, rate_accel, rate_jerk)?;
        let duration = ScalerConfig::default().duration;
        Ok(Self { duration, t_check, policy, mode, initial_check, min_rate, max_rate, rate, max_duration, nearest })
    }
}

impl ScalerConfig {
    /// The defaults around `duration` [s], `t_check` [s] and `policy`.
    pub fn new(duration: f64, t_check: f64, policy: Policy) -> Self {
        Self { duration, t_check, policy, ..Self::default() }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        check_positive("duration", self.duration)?;
        check_positive("t_check", self.t_check)?;
        self.policy.validate()?;
        if !(self.min_rate > 0.0 && self.min_rate <= 1.0) {
            return Err(Error::invalid("min_rate", format!("must be in (0, 1], got {}", self.min_rate)));
        }
        if !(self.max_rate >= 1.0 && self.max_rate.is_finite()) {
            return Err(Error::invalid("max_rate", format!("must be finite and >= 1, got {}", self.max_rate)));
        }
        self.rate.validate()?;
        // The slowest travel time must be a number: it is reported and compared with the clock.
        if !(self.duration / self.min_rate).is_finite() {
            return Err(Error::invalid("min_rate", format!("duration / min_rate overflows, got {}", self.min_rate)));
        }
        if let Some(deadline) = self.max_duration {
            check_positive("max_duration", deadline)?;
            let fastest = self.duration / self.max_rate;
            if deadline < fastest {
                return Err(Error::invalid(
                    "max_duration",
                    format!("{deadline} s is shorter than the path at max_rate ({fastest} s)"),
                ));
            }
        }
        self.nearest.validate()
    }
}

/// What a check measured: the error, and under the nearest-point modification the original
/// time that replaces `s_c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Tracking error [error unit]; non-finite counts as large.
    pub error: f64,
    /// Replacement for `s_c` [s] (nearest-point modification), or `None`.
    pub s_c: Option<f64>,
}

impl Measurement {
    /// A plain error with no replacement of `s_c`.
    pub fn error(error: f64) -> Self {
        Self { error, s_c: None }
    }
}

/// The outcome of one [`TimeScaler`] update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Original time `s` [s] for this clock time.
    pub s: f64,
    /// Rate `ds/dt` [1] (0 once finished).
    pub rate: f64,
    /// `d²s/dt²` [1/s]: non-zero only while a `rate_slew` ramp is active or under rate limits.
    pub rate_dot: f64,
    /// Whether a check fired at this update.
    pub checked: bool,
    /// Working, finished, or clock ignored.
    pub status: Status,
}

/// The changing part of a [`TimeScaler`], to save a scaler mid-motion and resume it exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalerState {
    /// Current rate `a` [1].
    pub rate: f64,
    /// Rate a `rate_slew` ramp is heading to [1].
    pub target: f64,
    /// Offset `b` [s] of `s = a·t + b`.
    pub offset: f64,
    /// Original time [s] at the last update.
    pub s: f64,
    /// Clock time [s] at which the motion ends under the current map.
    pub travel_time: f64,
    /// Clock time [s] of the last update (−∞ before the first).
    pub t_last: f64,
    /// Clock time [s] of the next check.
    pub t_next: f64,
    /// Whether the first update has happened.
    pub started: bool,
    /// Whether `s` has reached `T_orig`.
    pub finished: bool,
    /// The governed rate's state, with rate limits.
    pub governor: Option<GovernorState>,
    /// The speed-aware policy's fit (that policy only).
    pub speed_fit: Option<SpeedAwareState>,
}

/// The on-line time scaler: turns clock time and tracking error into original time.
#[derive(Debug, Clone)]
pub struct TimeScaler {
    cfg: ScalerConfig,
    /// Current rate `a` [1] (under rate limits: the last check's decision).
    rate: f64,
    /// Rate the slew ramp is heading to (equals `rate` without `rate_slew`).
    target: f64,
    /// Offset `b` [s] of `s = a·t + b`.
    offset: f64,
    s: f64,
    travel_time: f64,
    t_last: f64,
    t_next: f64,
    started: bool,
    finished: bool,
    /// The governed rate, with `rate_limits`.
    governor: Option<Governor>,
    /// The speed-aware policy's fit (that policy only).
    fit: Option<SpeedFit>,
}

impl TimeScaler {
    /// Builds a scaler at rest at `s = 0`; fails with the name of the first invalid field.
    /// With [`RateMode::Governed`] the rate is governed (`docs/smooth-scaling.md`): it starts at
    /// rest and moves to each check's decision (times the override, below the caps) along the
    /// time-optimal profile with `|s̈| ≤ accel`, `|s⃛| ≤ jerk`.
    pub fn new(cfg: ScalerConfig) -> Result<Self> {
        cfg.validate()?;
        Ok(Self::at_rest(cfg).floored())
    }

    fn at_rest(cfg: ScalerConfig) -> Self {
        // A deadline shorter than the path starts the motion at the rate that meets it (with rate
        // limits, `floored` then accounts for the ramp and the stop).
        let rate = cfg.max_duration.map_or(1.0, |d| (cfg.duration / d).clamp(1.0, cfg.max_rate));
        Self {
            cfg,
            rate,
            target: rate,
            offset: 0.0,
            s: 0.0,
            travel_time: cfg.duration / rate,
            t_last: f64::NEG_INFINITY,
            t_next: cfg.t_check,
            started: false,
            finished: false,
            governor: cfg.rate.limits().map(|limits| Governor::new(limits, cfg.duration)),
            fit: match &cfg.policy {
                Policy::SpeedAware(p) => Some(SpeedFit::new(p)),
                _ => None,
            },
        }
    }

    /// The state, for [`TimeScaler::from_state`] (allocates a copy of the speed caps).
    pub fn state(&self) -> ScalerState {
        // Destructured in full so that a new field cannot be forgotten here.
        let Self { cfg: _, rate, target, offset, s, travel_time, t_last, t_next, started, finished, ref governor, fit } =
            *self;
        let governor = governor.as_ref().map(Governor::state);
        let speed_fit = fit.as_ref().map(SpeedFit::state);
        ScalerState { rate, target, offset, s, travel_time, t_last, t_next, started, finished, governor, speed_fit }
    }

    /// A scaler with configuration `cfg` continuing from `state` (from [`TimeScaler::state`]);
    /// fails with the name of the first invalid field.
    pub fn from_state(cfg: ScalerConfig, state: ScalerState) -> Result<Self> {
        cfg.validate()?;
        let ScalerState {
            rate,
            target,
            offset,
            s,
            travel_time,
            t_last,
            t_next,
            started,
            finished,
            governor,
            speed_fit,
        } = state;
        for (field, value) in [("rate", rate), ("target", target)] {
            if !(value >= cfg.min_rate && value <= cfg.max_rate) {
                return Err(Error::invalid(field, format!("must be in [min_rate, max_rate], got {value}")));
            }
        }
        if !(s >= 0.0 && s <= cfg.duration) {
            return Err(Error::invalid("s", format!("must be in [0, duration], got {s}")));
        }
        if offset.is_nan() || travel_time.is_nan() || t_last.is_nan() || t_next.is_nan() {
            return Err(Error::invalid("state", "offset, travel_time, t_last and t_next must not be NaN"));
        }
        if governor.as_ref().map(|g| g.limits) != cfg.rate.limits() {
            return Err(Error::invalid("governor", "the saved governed state does not match the rate mode's limits"));
        }
        // A restored state is checked as a constructor's input: the governed rate within its bounds.
        if let Some(rate) = governor.as_ref().map(|g| g.rate).filter(|r| !(*r <= cfg.max_rate)) {
            return Err(Error::invalid("rate", format!("the governed rate must be in [0, max_rate], got {rate}")));
        }
        let governor = governor.map(|g| Governor::from_state(g, cfg.duration)).transpose()?;
        let fit = resumed_fit(&cfg.policy, speed_fit)?;
        Ok(Self { cfg, rate, target, offset, s, travel_time, t_last, t_next, started, finished, governor, fit })
    }

    /// The rate limits, if the rate is governed.
    pub fn rate_limits(&self) -> Option<RateLimits> {
        self.cfg.rate.limits()
    }

    /// Back to the state right after construction (the caps are kept, the override is 1 again).
    pub fn reset(&mut self) {
        let governor = self.governor.take().map(Governor::restarted);
        *self = Self { governor, ..Self::at_rest(self.cfg) }.floored();
    }

    /// The configuration.
    pub fn config(&self) -> &ScalerConfig {
        &self.cfg
    }

    /// Current rate `ds/dt` [1]; 0 once finished.
    pub fn rate(&self) -> f64 {
        if self.finished {
            0.0
        } else {
            self.governor.as_ref().map_or(self.rate, Governor::rate)
        }
    }

    /// Offset `b` [s] of the time map `s = a·t + b` at the last update.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// Clock time [s] at which `s` reaches `T_orig` under the current map (with a slew ramp,
    /// assuming the ramp completes; under rate limits, at the decision's rate from the last check).
    pub fn travel_time(&self) -> f64 {
        self.travel_time
    }

    /// Whether `s` has reached `T_orig`.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Original time `s` [s] at the last update.
    pub fn s(&self) -> f64 {
        self.s
    }

    /// Advances to clock time `t` [s] with a scalar tracking error (used only if a check fires).
    pub fn update(&mut self, t: f64, error: f64) -> Tick {
        self.update_with(t, |_| Measurement::error(error))
    }

    /// Advances to clock time `t` [s]; `measure(s_c)` is called only when a check fires, with the
    /// original time of the current reference, and returns the error measured against it.
    pub fn update_with<F: FnOnce(f64) -> Measurement>(&mut self, t: f64, measure: F) -> Tick {
        self.update_along(t, |s_c| (measure(s_c), PathSpeed::UNIT))
    }

    /// Like [`TimeScaler::update_with`]; `measure(s_c)` also says how fast the path moves there
    /// (what the speed-aware policy fits the error against).
    pub fn update_along<F: FnOnce(f64) -> (Measurement, PathSpeed)>(&mut self, t: f64, measure: F) -> Tick {
        if !t.is_finite() || t < self.t_last {
            return self.tick(false, Status::ClockIgnored);
        }
        let first = !self.started;
        self.advance(t, first);
        self.started = true;
        let initial = first && self.cfg.initial_check;
        let due = initial || t >= self.t_next - CHECK_SLACK;
        if !due || self.finished {
            return self.tick(false, self.status());
        }
        self.t_next = ((t + CHECK_SLACK) / self.cfg.t_check).floor().max(0.0) * self.cfg.t_check + self.cfg.t_check;
        if let Some(g) = &self.governor {
            // Paused or stopped: no check, so the decision is the one from before.
            if g.hold() != Hold::Run {
                return self.tick(false, self.status());
            }
        }
        let (m, speed) = measure(self.s);
        // Under rate limits `s` moves only along the profile: a replacement of `s_c` is ignored.
        let s_c = match m.s_c.filter(|s| s.is_finite() && self.governor.is_none()) {
            Some(s) => s.clamp(0.0, self.cfg.duration),
            None => self.s,
        };
        let mut c = self.factor_at(m.error, speed);
        if initial {
            c = c.min(1.0);
        }
        self.retime(t, s_c, c);
        self.tick(true, self.status())
    }

    /// The policy's factor for error `e` measured at `speed` (the speed-aware fit learns from it).
    fn factor_at(&mut self, e: f64, speed: PathSpeed) -> f64 {
        let rate = self.rate();
        match (&self.cfg.policy, &mut self.fit) {
            (Policy::SpeedAware(p), Some(fit)) => fit.check(p, self.cfg.t_check, e, rate, speed),
            (policy, _) => policy.factor(e),
        }
    }

    /// The mode the factor acts in: the speed-aware policy gives the rate itself (`absolute`).
    fn mode(&self) -> Mode {
        match self.cfg.policy {
            Policy::SpeedAware(_) => Mode::Absolute,
            _ => self.cfg.mode,
        }
    }

    /// The speed-aware policy's estimate after the last check (`None` before it, or for another
    /// policy).
    pub fn estimate(&self) -> Option<SpeedEstimate> {
        self.fit.as_ref().and_then(SpeedFit::estimate)
    }

    fn status(&self) -> Status {
        if self.finished {
            Status::Finished
        } else {
            Status::Working
        }
    }

    fn tick(&self, checked: bool, status: Status) -> Tick {
        if let Some(g) = &self.governor {
            let rate_dot = if self.finished { 0.0 } else { g.rate_dot() };
            return Tick { s: self.s, rate: self.rate(), rate_dot, checked, status };
        }
        let ramping = !self.finished && self.target != self.rate;
        let rate_dot = match self.cfg.rate.slew() {
            Some(slew) if ramping => slew.copysign(self.target - self.rate),
            _ => 0.0,
        };
        Tick { s: self.s, rate: self.rate(), rate_dot, checked, status }
    }

    /// Moves `s` along the map to clock time `t` (≥ the last one).
    fn advance(&mut self, t: f64, first: bool) {
        if let Some(g) = &mut self.governor {
            // The motion starts at rest at t = 0.
            let since = if first { 0.0 } else { self.t_last.max(0.0) };
            self.s = g.advance(self.s, t - since, self.rate);
            self.t_last = t;
            self.offset = self.s - g.rate() * t;
            // The end check's rounding slack may touch T_orig a little early: finished once at rest.
            self.finished = self.s >= self.cfg.duration && g.at_rest();
            return;
        }
        let s = match self.cfg.rate.slew() {
            Some(slew) if !first => self.s + self.ramp(t - self.t_last, slew),
            _ => self.rate * t + self.offset,
        };
        self.t_last = t;
        self.s = s.max(self.s).min(self.cfg.duration);
        if self.cfg.rate.slew().is_some() {
            self.offset = self.s - self.rate * t;
        }
        if self.s >= self.cfg.duration {
            self.finished = true;
        }
    }

    /// Distance in `s` covered over `dt` while the rate ramps towards its target; updates the rate.
    fn ramp(&mut self, dt: f64, slew: f64) -> f64 {
        let gap = self.target - self.rate;
        let ramp_time = gap.abs() / slew;
        if dt < ramp_time {
            let end = self.rate + slew.copysign(gap) * dt;
            let ds = 0.5 * (self.rate + end) * dt;
            self.rate = end;
            ds
        } else {
            let ds = 0.5 * (self.rate + self.target) * ramp_time + self.target * (dt - ramp_time);
            self.rate = self.target;
            ds
        }
    }

    /// Steps 3-4 of the check: new travel time from factor `c`, then the map through `(t_c, s_c)`.
    fn retime(&mut self, t_c: f64, s_c: f64, c: f64) {
        let (cfg, mode) = (self.cfg, self.mode());
        let unmoved = s_c == self.s;
        self.s = s_c;
        if s_c >= cfg.duration {
            // Under rate limits the motion has finished only once at rest.
            self.finished = self.governor.as_ref().is_none_or(Governor::at_rest);
            return;
        }
        // Step 4 applies only if T_new ≠ T_old: a factor of 1 in `total` or `remaining` mode
        // keeps the map exactly (recomputing it would only add rounding).
        if unmoved && c == 1.0 && mode != Mode::Absolute && self.on_time(t_c, s_c) {
            return;
        }
        if self.governor.is_some() {
            return self.decide(t_c, s_c, c);
        }
        let remaining = cfg.duration - s_c;
        let t_new = match mode {
            Mode::Total => self.travel_time / c,
            Mode::Remaining => t_c + (self.travel_time - t_c) / c,
            Mode::Absolute => t_c + remaining / c,
        };
        let rate = if t_new > t_c { remaining / (t_new - t_c) } else { f64::INFINITY };
        let rate = if rate.is_nan() { cfg.max_rate } else { rate.clamp(cfg.min_rate, cfg.max_rate) };
        let rate = self.in_time(t_c, s_c, rate);
        self.target = rate;
        match cfg.rate.slew() {
            None => {
                self.rate = rate;
                self.offset = s_c - rate * t_c;
                self.travel_time = t_c + remaining / rate;
            }
            Some(slew) => {
                // A target equal to the current rate up to rounding is the current rate: else a
                // ramp a few ulps long reports rate_dot = ±rate_slew (a spike in ddq_ref).
                if (rate - self.rate).abs() <= RATE_SNAP * self.rate {
                    self.target = self.rate;
                }
                self.offset = s_c - self.rate * t_c;
                self.travel_time = t_c + ramped_arrival(remaining, self.rate, self.target, slew);
            }
        }
    }
}

impl TimeScaler {
    /// Under rate limits, steps 3-4 of the check set the decision `a` (the profile's target before
    /// the override and the caps): the modes act on the map at the decision's rate through the
    /// current point, `T_old = t_c + (T_orig − s_c)/a` (`docs/smooth-scaling.md`).
    fn decide(&mut self, t_c: f64, s_c: f64, c: f64) {
        let cfg = self.cfg;
        let remaining = cfg.duration - s_c;
        let t_old = t_c + remaining / self.rate;
        let t_new = match self.mode() {
            Mode::Total => t_old / c,
            Mode::Remaining => t_c + (t_old - t_c) / c,
            Mode::Absolute => t_c + remaining / c,
        };
        let rate = if t_new > t_c { remaining / (t_new - t_c) } else { f64::INFINITY };
        let rate = if rate.is_nan() { cfg.max_rate } else { rate.clamp(cfg.min_rate, cfg.max_rate) };
        let rate = self.in_time(t_c, s_c, rate);
        self.rate = rate;
        self.target = rate;
        self.travel_time = t_c + remaining / rate;
    }

    /// This scaler with its decision raised (if needed) to the deadline's floor from its current
    /// state (rate limits only): at construction, and after the override or the caps change.
    fn floored(mut self) -> Self {
        self.refloor();
        self
    }

    fn refloor(&mut self) {
        // Without rate limits the start's rate `T_orig / max_duration` is the floor already.
        if self.governor.is_none() || self.finished {
            return;
        }
        let (t, s) = (self.now(), self.s);
        if self.on_time(t, s) {
            return;
        }
        self.rate = self.in_time(t, s, self.rate);
        self.target = self.rate;
        self.travel_time = t + (self.cfg.duration - s) / self.rate;
    }

    /// Whether the current decision (the slew's target) ends the motion by the deadline from
    /// clock time `t` [s] at original time `s` [s] (true without a deadline).
    fn on_time(&self, t: f64, s: f64) -> bool {
        self.cfg.max_duration.is_none_or(|d| t + self.arrival(s, self.target) <= d + DEADLINE_SLACK * d.max(1.0))
    }

    /// The smallest rate at least `rate` [1] (within `max_rate`) that still ends the motion by
    /// the deadline, from clock time `t_c` [s] at original time `s_c` [s]: the deadline's floor
    /// `(T_orig − s)/(max_duration − t)`, with the slew's ramp or the governed rate's profile (the
    /// override, the lowest cap ahead, the stop at the end) accounted for. Without a deadline,
    /// `rate` itself.
    fn in_time(&self, t_c: f64, s_c: f64, rate: f64) -> f64 {
        let Some(deadline) = self.cfg.max_duration else {
            return rate;
        };
        let (left, max_rate) = (deadline - t_c, self.cfg.max_rate);
        if !(left > 0.0) {
            return max_rate;
        }
        let arrives = |r: f64| self.arrival(s_c, r) <= left;
        if arrives(rate) {
            return rate;
        }
        if !arrives(max_rate) {
            // Too late even at the fastest: `progress().late` says so.
            return max_rate;
        }
        // The arrival time falls as the rate rises: bisect for the smallest rate in time.
        let (mut lo, mut hi) = (rate, max_rate);
        for _ in 0..DEADLINE_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if arrives(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }

    /// Time [s] from original time `s` [s] to the end if the rate heads to `rate` [1] now: at
    /// once, along the slew's ramp, or along the governed profile (times the override, below the
    /// lowest cap ahead), then stopping at the end.
    fn arrival(&self, s: f64, rate: f64) -> f64 {
        if let Some(g) = &self.governor {
            return g.arrival(s, rate);
        }
        let remaining = self.cfg.duration - s;
        match self.cfg.rate.slew() {
            Some(slew) => ramped_arrival(remaining, self.rate, rate, slew),
            None => remaining / rate,
        }
    }

    /// Clock time [s] of the last update (0 before the first).
    fn now(&self) -> f64 {
        if self.started {
            self.t_last.max(0.0)
        } else {
            0.0
        }
    }

    /// Whether the deadline cannot be met any more even at the fastest the rate limits, the
    /// override and the caps allow (false without a deadline or once finished).
    fn late(&self) -> bool {
        let Some(deadline) = self.cfg.max_duration else {
            return false;
        };
        if self.finished {
            return self.t_last > deadline;
        }
        let fastest = match &self.governor {
            Some(g) => g.fastest(self.s, self.cfg.max_rate),
            None => self.arrival(self.s, self.cfg.max_rate),
        };
        self.now() + fastest > deadline + DEADLINE_SLACK * deadline.max(1.0)
    }

    fn governor_mut(&mut self, what: &str) -> Result<&mut Governor> {
        self.governor.as_mut().ok_or_else(|| {
            Error::invalid("rate_limits", format!("{what} needs the governed rate: set rate_accel and rate_jerk"))
        })
    }

    /// Sets the operator override [1] in [0, 1] (any time; the governed rate follows it along
    /// the profile). Needs rate limits.
    pub fn set_override(&mut self, fraction: f64) -> Result<()> {
        self.governor_mut("the override")?.set_override(fraction)?;
        self.refloor();
        Ok(())
    }

    /// The operator override [1] (1 without rate limits).
    pub fn speed_override(&self) -> f64 {
        self.governor.as_ref().map_or(1.0, Governor::speed_override)
    }

    /// Installs speed caps over the path (replacing earlier ones); precomputes what the
    /// certificate reads (allocates). Needs rate limits; the caps must cover `T_orig`.
    pub fn set_caps(&mut self, caps: &SpeedCaps) -> Result<()> {
        self.governor_mut("a speed cap")?.set_caps(caps)?;
        self.refloor();
        Ok(())
    }

    /// Brings the rate to 0 along the profile and holds the reference at rest on the path; no
    /// check fires while paused. Needs rate limits.
    pub fn pause(&mut self) -> Result<()> {
        let g = self.governor_mut("pause")?;
        if g.hold() == Hold::Run {
            g.set_hold(Hold::Pause);
        }
        Ok(())
    }

    /// Returns from a pause to the governed rate. Fails after a stop (reset to start again).
    pub fn resume(&mut self) -> Result<()> {
        let g = self.governor_mut("resume")?;
        match g.hold() {
            Hold::Stop => Err(Error::invalid("resume", "the motion was stopped; reset it to start again")),
            _ => {
                g.set_hold(Hold::Run);
                Ok(())
            }
        }
    }

    /// Brakes as fast as the rate limits allow, for good (until `reset`), and says when (clock
    /// time, from the last update) and where the reference comes to rest. Needs rate limits.
    pub fn stop(&mut self) -> Result<StopReport> {
        let (t0, s0, finished) = (if self.started { self.t_last } else { 0.0 }, self.s, self.finished);
        let g = self.governor_mut("stop")?;
        g.set_hold(Hold::Stop);
        if finished {
            return Ok(StopReport { t_rest: t0, s_rest: s0 });
        }
        let (duration, distance) = g.braking();
        Ok(StopReport { t_rest: t0 + duration, s_rest: s0 + distance })
    }

    /// Progress for an execution monitor: `s`, fraction done, remaining time at the current rate
    /// and a bound on it that holds whatever the error does.
    pub fn progress(&self) -> Progress {
        let cfg = &self.cfg;
        let (s, rate) = (self.s, self.rate());
        let hold = self.governor.as_ref().map_or(Hold::Run, Governor::hold);
        let (remaining, remaining_bound) = if self.finished {
            (0.0, 0.0)
        } else {
            let remaining = if rate > 0.0 { (cfg.duration - s) / rate } else { f64::INFINITY };
            (remaining, self.remaining_bound())
        };
        Progress {
            s,
            fraction: s / cfg.duration,
            rate,
            remaining,
            remaining_bound,
            paused: hold == Hold::Pause,
            stopped: hold == Hold::Stop,
            finished: self.finished,
            late: self.late(),
        }
    }

    /// The smallest decision any future check can make: the rate clamp's floor, or in `absolute`
    /// mode the policy's slowest factor clamped.
    fn slowest_decision(&self) -> f64 {
        let cfg = &self.cfg;
        match self.mode() {
            Mode::Absolute => cfg.policy.slowest().clamp(cfg.min_rate, cfg.max_rate),
            Mode::Total | Mode::Remaining => cfg.min_rate,
        }
    }

    fn remaining_bound(&self) -> f64 {
        let slowest = self.slowest_decision();
        let bound = match &self.governor {
            Some(g) => g.remaining_bound(self.s, slowest),
            // The rate (also while a slew ramp runs) is never below a decision.
            None => (self.cfg.duration - self.s) / slowest,
        };
        match self.cfg.max_duration {
            // The current decision ends in time, and every check keeps it so.
            Some(deadline)
                if self.on_time(self.now(), self.s) && self.governor.as_ref().is_none_or(|g| g.hold() == Hold::Run) =>
            {
                bound.min((deadline - self.now()).max(0.0))
            }
            _ => bound,
        }
    }

    /// The rate as the speed-scaling factor of `control_msgs/msg/SpeedScalingFactor` (`ṡ`, or
    /// `100·ṡ` in percent; 0 once finished). Under rate limits its change is bounded:
    /// `|df/dt| ≤ rate_accel`, `|d²f/dt²| ≤ rate_jerk` (times 100 in percent).
    pub fn speed_factor(&self, unit: SpeedFactorUnit) -> f64 {
        let rate = self.rate().max(0.0);
        match unit {
            SpeedFactorUnit::Fraction => rate,
            SpeedFactorUnit::Percent => 100.0 * rate,
        }
    }
}

/// The governor's operations on an owner of a time scaler (the scaler itself, a tracking
/// scaler): the bindings write each operation once, for every owner. See the methods of the
/// same names on [`TimeScaler`].
pub trait Governed {
    /// The time scaler.
    fn time_scaler(&self) -> &TimeScaler;
    /// The time scaler, to change it (its duration must stay the owner's).
    fn time_scaler_mut(&mut self) -> &mut TimeScaler;

    /// Sets the operator override [1] in [0, 1]; needs rate limits.
    fn set_override(&mut self, fraction: f64) -> Result<()> {
        self.time_scaler_mut().set_override(fraction)
    }
    /// The operator override [1] (1 without rate limits).
    fn speed_override(&self) -> f64 {
        self.time_scaler().speed_override()
    }
    /// Installs speed caps over the path; needs rate limits.
    fn set_caps(&mut self, caps: &SpeedCaps) -> Result<()> {
        self.time_scaler_mut().set_caps(caps)
    }
    /// Brings the rate to rest and holds; needs rate limits.
    fn pause(&mut self) -> Result<()> {
        self.time_scaler_mut().pause()
    }
    /// Returns from a pause to the governed rate.
    fn resume(&mut self) -> Result<()> {
        self.time_scaler_mut().resume()
    }
    /// Brakes as fast as allowed, for good; where and when the motion comes to rest.
    fn stop(&mut self) -> Result<StopReport> {
        self.time_scaler_mut().stop()
    }
    /// Progress for an execution monitor.
    fn progress(&self) -> Progress {
        self.time_scaler().progress()
    }
    /// The rate as a speed-scaling factor.
    fn speed_factor(&self, unit: SpeedFactorUnit) -> f64 {
        self.time_scaler().speed_factor(unit)
    }
    /// The rate limits, if the rate is governed.
    fn rate_limits(&self) -> Option<RateLimits> {
        self.time_scaler().rate_limits()
    }
}

impl Governed for TimeScaler {
    fn time_scaler(&self) -> &TimeScaler {
        self
    }
    fn time_scaler_mut(&mut self) -> &mut TimeScaler {
        self
    }
}

/// The fit a resumed scaler continues: the saved one (its values checked), or a fresh one.
fn resumed_fit(policy: &Policy, saved: Option<SpeedAwareState>) -> Result<Option<SpeedFit>> {
    match (policy, saved) {
        (Policy::SpeedAware(p), None) => Ok(Some(SpeedFit::new(p))),
        (Policy::SpeedAware(_), Some(state)) => {
            let finite = state.gains.iter().chain(&state.covariance).all(|v| v.is_finite());
            if !finite || state.gains.iter().any(|k| *k < 0.0) || state.last.iter().any(|v| v.is_infinite()) {
                return Err(Error::invalid(
                    "speed_fit",
                    "the gains must be finite and >= 0, the covariance finite, the last sample finite or NaN",
                ));
            }
            Ok(Some(SpeedFit::from_state(state)))
        }
        (_, None) => Ok(None),
        (_, Some(_)) => Err(Error::invalid("speed_fit", "is the speed-aware policy's state; the policy is another")),
    }
}

/// Time to cover `distance` [s of path] starting at rate `from` and ramping at `slew` to `to`.
fn ramped_arrival(distance: f64, from: f64, to: f64, slew: f64) -> f64 {
    let ramp_time = (to - from).abs() / slew;
    let ramp_distance = 0.5 * (from + to) * ramp_time;
    if ramp_distance >= distance {
        // Arrives during the ramp: solve from·τ + ½·acc·τ² = distance.
        let acc = slew.copysign(to - from);
        if acc == 0.0 {
            return distance / from;
        }
        let disc = (from * from + 2.0 * acc * distance).max(0.0);
        (disc.sqrt() - from) / acc
    } else {
        ramp_time + (distance - ramp_distance) / to
    }
}
