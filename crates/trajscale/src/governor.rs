//! The rate governor of the jerk-limited scaler (beyond the paper, `docs/smooth-scaling.md`): the
//! commanded rate is the check's decision times an operator override, limited by speed caps known
//! along the path, and reached along the jerk-limited [`RateProfile`]; pause, resume and stop on
//! the path; progress with a bound on the remaining time.
//!
//! Safety of the caps and of the path's end rests on a certificate checked every tick: a state is
//! *certified* if a fallback profile from it provably never exceeds a cap and comes to rest by
//! `T_orig`. A tick takes the profile to the goal if its end is certified; otherwise it follows that
//! profile only as long as it stays certified (bisection) and the certified fallback afterwards.

use crate::error::{check_len, check_positive, Error, Result};
use crate::metric::TaskMap;
use crate::path::Path;
use crate::rate_profile::{RateProfile, RateState};

/// Relative slack of the cap and end comparisons (rounding of the closed-form profiles).
const SLACK: f64 = 1e-12;

/// A motion at rest this close to `T_orig` (relative to `max(T_orig, 1)`) has finished.
const END_SNAP: f64 = 1e-9;

/// Halvings of a tick when it searches the last certified instant (the tick / 2³⁰).
const BISECTIONS: usize = 30;

/// Bounds of the jerk-limited rate: `|s̈| ≤ rate_accel`, `|s⃛| ≤ rate_jerk`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateLimits {
    /// Largest rate acceleration `|s̈|` [1/s] (finite, > 0).
    pub rate_accel: f64,
    /// Largest rate jerk `|s⃛|` [1/s²] (finite, > 0).
    pub rate_jerk: f64,
}

impl RateLimits {
    /// Checks both bounds; the error names `rate_accel` or `rate_jerk`.
    pub fn validate(&self) -> Result<()> {
        check_positive("rate_accel", self.rate_accel)?;
        check_positive("rate_jerk", self.rate_jerk)
    }

    /// The time-optimal profile from `(rate, rate_dot)` to `target` within these bounds.
    pub fn profile(&self, rate: f64, rate_dot: f64, target: f64) -> RateProfile {
        RateProfile::new(rate, rate_dot, target, self.rate_accel, self.rate_jerk)
    }
}

/// Most cells of computed speed caps (each samples the path three times).
pub const MAX_CELLS: usize = 1_000_000;
/// Most coordinates of a tool map of a tool speed cap.
pub const MAX_TOOL_DIM: usize = 1_024;

/// Speed caps known in advance along the path: `ṡ ≤ caps[k]` [1] for `s` in the k-th of `n` equal
/// cells of `[0, T_orig]`. A cap computed from the path is the smallest over its whole (closed)
/// cell, so it holds between the cells' ends too.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedCaps {
    duration: f64,
    caps: Vec<f64>,
}

impl SpeedCaps {
    /// Caps [1] per cell (each > 0; `+inf`: no cap there) over `[0, duration]` [s].
    pub fn from_cells(duration: f64, caps: Vec<f64>) -> Result<Self> {
        check_positive("duration", duration)?;
        if caps.is_empty() {
            return Err(Error::TooFewPoints { field: "caps", min: 1, got: 0 });
        }
        if let Some(bad) = caps.iter().find(|c| !(**c > 0.0)) {
            return Err(Error::invalid("caps", format!("each cap must be > 0 (or +inf), got {bad}")));
        }
        Ok(Self { duration, caps })
    }

    /// Joint velocity limits `v_max` [joint unit/s] (`len = dof`, each finite and > 0):
    /// `ṡ ≤ min_i v_max_i / |θ_i'(s)|`, over `cells` (≥ 1) cells.
    pub fn joint_velocity(path: &impl Path, v_max: &[f64], cells: usize) -> Result<Self> {
        check_len("joint_velocity", path.dof(), v_max.len())?;
        if let Some(bad) = v_max.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(Error::invalid("joint_velocity", format!("each limit must be finite and > 0, got {bad}")));
        }
        let dof = path.dof();
        let (mut q, mut ddq) = (vec![0.0; dof], vec![0.0; dof]);
        let slopes = sample_slopes(path.duration(), cells, dof, |s, out| path.eval(s, &mut q, out, &mut ddq))?;
        let caps = (0..cells)
            .map(|k| {
                (0..dof)
                    .map(|i| v_max[i] / cell_bound(&slopes, dof, k, |row| row[i].abs(), |a, b| (a[i] - b[i]).abs()))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        Self::from_cells(path.duration(), caps)
    }

    /// A tool speed limit `v_max` [task unit/s] (finite, > 0) through the task map `map` (reading
    /// the path's joints): `ṡ ≤ v_max / ‖dp/ds‖` with `p = map(θ(s))`, over `cells` (≥ 1) cells.
    /// `dp/ds` is taken by central differences of the map.
    pub fn tool_speed<P: Path, K: TaskMap + ?Sized>(path: &P, map: &K, v_max: f64, cells: usize) -> Result<Self> {
        check_len("tool map dof", path.dof(), map.dof())?;
        check_positive("tool_speed", v_max)?;
        if !(1..=MAX_TOOL_DIM).contains(&map.dim()) {
            return Err(Error::invalid(
                "tool_dim",
                format!("the tool map gives {} coordinates; it must give 1 to {MAX_TOOL_DIM}", map.dim()),
            ));
        }
        let (dof, dim, duration) = (path.dof(), map.dim(), path.duration());
        let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        let (mut lo, mut hi) = (vec![0.0; dim], vec![0.0; dim]);
        let step = 1e-6 * duration;
        let slopes = sample_slopes(duration, cells, dim, |s, out| {
            // A central difference inside [0, T] (the path clamps s, which would halve it).
            let (a, b) = ((s - step).max(0.0), (s + step).min(duration));
            path.eval(a, &mut q, &mut dq, &mut ddq);
            map.point(&q, &mut lo);
            path.eval(b, &mut q, &mut dq, &mut ddq);
            map.point(&q, &mut hi);
            for ((o, h), l) in out.iter_mut().zip(&hi).zip(&lo) {
                *o = (h - l) / (b - a);
            }
        })?;
        let norm = |row: &[f64]| row.iter().map(|v| v * v).sum::<f64>().sqrt();
        let gap = |a: &[f64], b: &[f64]| crate::metric::distance(a, b);
        let caps = (0..cells).map(|k| v_max / cell_bound(&slopes, dim, k, norm, gap)).collect();
        Self::from_cells(duration, caps)
    }

    /// The caps of `path` from joint velocity limits [joint unit/s] (`len = dof`), a tool speed
    /// limit [task unit/s] through a task map and a tool angular speed limit [rad/s] through a
    /// rotation map (see [`SpeedCaps::tool_angular_speed`]), the smallest in each cell, over
    /// `cells` cells; at least one must be given.
    pub fn for_path<P: Path, K: TaskMap + ?Sized>(
        path: &P,
        joint_velocity: Option<&[f64]>,
        tool: Option<(&K, f64)>,
        angular: Option<(&K, f64)>,
        cells: usize,
    ) -> Result<Self> {
        let joint = joint_velocity.map(|v| Self::joint_velocity(path, v, cells)).transpose()?;
        let tool = tool.map(|(map, v)| Self::tool_speed(path, map, v, cells)).transpose()?;
        let angular = angular.map(|(map, w)| Self::tool_angular_speed(path, map, w, cells)).transpose()?;
        let mut caps: Option<SpeedCaps> = None;
        for c in [joint, tool, angular].into_iter().flatten() {
            caps = Some(match caps {
                Some(a) => a.min(&c)?,
                None => c,
            });
        }
        caps.ok_or_else(|| Error::invalid("caps", "set joint_velocity, tool_speed or tool_angular_speed"))
    }

    /// A tool angular speed limit `w_max` [rad/s] (finite, > 0) through `rotation`, a task map of
    /// dimension 9 writing the tool frame's rotation matrix divided by √2 (as
    /// `robot::multibody::FrameRotation` does): then `‖d(point)/ds‖ = ‖ω‖/ṡ` exactly
    /// (`‖Ṙ‖_F = ‖ω̂·R‖_F = √2·‖ω‖`), and the caps `ṡ ≤ w_max / ‖ω/ṡ‖` are [`SpeedCaps::tool_speed`]'s,
    /// with the same bound over each cell.
    pub fn tool_angular_speed<P: Path, K: TaskMap + ?Sized>(
        path: &P,
        rotation: &K,
        w_max: f64,
        cells: usize,
    ) -> Result<Self> {
        check_len("rotation map dim", 9, rotation.dim())?;
        check_positive("tool_angular_speed", w_max)?;
        Self::tool_speed(path, rotation, w_max, cells)
    }

    /// The smaller of two caps in each cell (both over the same duration and cells).
    pub fn min(&self, other: &SpeedCaps) -> Result<Self> {
        check_len("caps", self.caps.len(), other.caps.len())?;
        if (self.duration - other.duration).abs() > 1e-9 * self.duration.max(1.0) {
            return Err(Error::invalid("duration", format!("{} s is not {} s", other.duration, self.duration)));
        }
        let caps = self.caps.iter().zip(&other.caps).map(|(a, b)| a.min(*b)).collect();
        Ok(Self { duration: self.duration, caps })
    }

    /// The cap [1] at original time `s` [s] (clamped to `[0, T_orig]`).
    pub fn cap(&self, s: f64) -> f64 {
        self.caps[cell_of(s, self.caps.len() as f64 / self.duration, self.caps.len())]
    }

    /// The caps per cell [1].
    pub fn caps(&self) -> &[f64] {
        &self.caps
    }

    /// The original travel time `T_orig` [s] the cells cover.
    pub fn duration(&self) -> f64 {
        self.duration
    }
}

/// `slope(s)` (`len = width`) at the ends and the middle of each of `cells` cells (row-major).
fn sample_slopes(
    duration: f64,
    cells: usize,
    width: usize,
    mut slope: impl FnMut(f64, &mut [f64]),
) -> Result<Vec<f64>> {
    if cells == 0 {
        return Err(Error::invalid("cells", "must be at least 1"));
    }
    if cells > MAX_CELLS {
        return Err(Error::invalid("cells", format!("must be at most {MAX_CELLS}, got {cells}")));
    }
    let points = 2 * cells + 1;
    let mut rows = Vec::new();
    rows.try_reserve_exact(points.saturating_mul(width))
        .map_err(|_| Error::invalid("cells", format!("{cells} cells of {width} values do not fit in memory")))?;
    rows.resize(points * width, 0.0);
    for (i, row) in rows.chunks_exact_mut(width).enumerate() {
        slope(duration * i as f64 / (points - 1) as f64, row);
    }
    Ok(rows)
}

/// A bound of a slope's size over cell `k`: the largest size at its three samples plus the
/// largest change between neighbouring samples (which covers a maximum between them to second
/// order).
fn cell_bound(
    rows: &[f64],
    width: usize,
    k: usize,
    size: impl Fn(&[f64]) -> f64,
    change: impl Fn(&[f64], &[f64]) -> f64,
) -> f64 {
    let row = |i: usize| &rows[i * width..(i + 1) * width];
    let (a, m, b) = (row(2 * k), row(2 * k + 1), row(2 * k + 2));
    size(a).max(size(m)).max(size(b)) + change(a, m).max(change(m, b))
}

/// The cell of `s` among `n` cells, `inv_cell` = cells per second of original time.
fn cell_of(s: f64, inv_cell: f64, n: usize) -> usize {
    // `as usize` saturates: negative and NaN give 0.
    ((s * inv_cell) as usize).min(n - 1)
}

/// The caps with what the certificate reads from them, precomputed over `s` (backward passes).
#[derive(Debug, Clone)]
struct CapTable {
    duration: f64,
    inv_cell: f64,
    caps: Vec<f64>,
    /// `rest_by[k]` = min over cells `j ≥ k` of `s_j + caps[j]² / (2·rate_accel)` [s]: a brake at full
    /// `rate_accel` that comes to rest before it stays below every cap from cell k on (`+inf` at `n`).
    rest_by: Vec<f64>,
    /// `lowest[k]` = the lowest cap from cell k on (`+inf` at `n`).
    lowest: Vec<f64>,
    /// `highest[k]` = the highest cap from cell k on (0 at `n`).
    highest: Vec<f64>,
    /// Sparse table: row `l` holds the lowest cap over cells `k .. k + 2^l` (row-major, `n` wide).
    spans: Vec<f64>,
    /// `1 / (2·rate_accel)` [s].
    half_inv_rate_accel: f64,
}

impl CapTable {
    fn new(caps: &SpeedCaps, rate_accel: f64) -> Self {
        let n = caps.caps.len();
        let cell = caps.duration / n as f64;
        let half_inv_rate_accel = 0.5 / rate_accel;
        let (mut rest_by, mut lowest) = (vec![f64::INFINITY; n + 1], vec![f64::INFINITY; n + 1]);
        let mut highest = vec![0.0f64; n + 1];
        for (k, &c) in caps.caps.iter().enumerate().rev() {
            rest_by[k] = rest_by[k + 1].min(k as f64 * cell + c * c * half_inv_rate_accel);
            lowest[k] = lowest[k + 1].min(c);
            highest[k] = highest[k + 1].max(c);
        }
        let levels = (usize::BITS - n.leading_zeros()) as usize;
        let mut spans = vec![f64::INFINITY; levels * n];
        spans[..n].copy_from_slice(&caps.caps);
        for l in 1..levels {
            let half = 1 << (l - 1);
            for k in 0..=n - (1 << l) {
                spans[l * n + k] = spans[(l - 1) * n + k].min(spans[(l - 1) * n + k + half]);
            }
        }
        Self {
            duration: caps.duration,
            inv_cell: n as f64 / caps.duration,
            caps: caps.caps.clone(),
            rest_by,
            lowest,
            highest,
            spans,
            half_inv_rate_accel,
        }
    }

    fn cell(&self, s: f64) -> usize {
        cell_of(s, self.inv_cell, self.caps.len())
    }

    fn lowest_ahead(&self, s: f64) -> f64 {
        self.lowest[self.cell(s)]
    }

    fn highest_ahead(&self, s: f64) -> f64 {
        self.highest[self.cell(s)]
    }

    /// The lowest cap over the cells from `a` to `b` [s] (`a ≤ b`).
    fn lowest_between(&self, a: f64, b: f64) -> f64 {
        let n = self.caps.len();
        let i = self.cell(a);
        let j = self.cell(b).max(i);
        let l = (usize::BITS - 1 - (j - i + 1).leading_zeros()) as usize;
        self.spans[l * n + i].min(self.spans[l * n + j + 1 - (1 << l)])
    }

    /// The latest rest point [s] of a full-`rate_accel` brake that stays below every cap from `x` on.
    fn rest_by(&self, x: f64) -> f64 {
        if x >= self.duration {
            return f64::INFINITY;
        }
        let k = self.cell(x);
        (x + self.caps[k] * self.caps[k] * self.half_inv_rate_accel).min(self.rest_by[k + 1])
    }
}

/// What the operator asked the rate to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Follow the governed rate.
    Run,
    /// Come to rest and hold until `resume`.
    Pause,
    /// Come to rest for good.
    Stop,
}

/// Where a stop brings the motion to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopReport {
    /// Clock time [s] at which the rate reaches 0.
    pub t_rest: f64,
    /// Original time `s` [s] where the reference comes to rest.
    pub s_rest: f64,
}

/// Progress of the motion for an execution monitor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Original time `s` [s].
    pub s: f64,
    /// Fraction of the path done, `s / T_orig` [1].
    pub fraction: f64,
    /// Rate `ṡ` [1].
    pub rate: f64,
    /// Remaining time at the current rate, `(T_orig − s) / ṡ` [s] (`+inf` at rest, 0 once finished).
    pub remaining: f64,
    /// A bound on the remaining time [s] that holds whatever the error does, as long as the
    /// override is not lowered and no pause or stop comes: from the policy's slowest factor, the
    /// rate clamp and the caps (`+inf` while paused, stopped, or at override 0).
    pub remaining_bound: f64,
    /// Paused (at rest or on the way there).
    pub paused: bool,
    /// Stopped (at rest or on the way there).
    pub stopped: bool,
    /// `s` has reached `T_orig`.
    pub finished: bool,
    /// The deadline (`max_duration`) cannot be met any more, even at the fastest the rate
    /// limits, the override and the caps allow (false without a deadline).
    pub late: bool,
}

/// The unit of the speed-scaling factor (`control_msgs/msg/SpeedScalingFactor`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SpeedFactorUnit {
    /// `ṡ` itself: 1 is nominal speed, 0 a full pause (joint_trajectory_controller).
    #[default]
    Fraction,
    /// `100·ṡ` (Universal Robots' speed-scaling broadcaster).
    Percent,
}

/// The governed part of a scaler's saved state ([`crate::ScalerState`]), to resume it exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct GovernorState {
    /// The rate limits.
    pub limits: RateLimits,
    /// The installed speed caps, if any.
    pub caps: Option<SpeedCaps>,
    /// Rate `ṡ` [1] (≥ 0).
    pub rate: f64,
    /// Rate acceleration `s̈` [1/s].
    pub rate_dot: f64,
    /// Operator override [1] in [0, 1].
    pub speed_override: f64,
    /// Running, paused or stopped.
    pub hold: Hold,
    /// The rate level [1] the certified fallback heads to while it is in use.
    pub fallback: Option<f64>,
}

/// The state of the governed rate (inside a [`crate::TimeScaler`] with rate limits).
#[derive(Debug, Clone)]
pub(crate) struct Governor {
    limits: RateLimits,
    duration: f64,
    caps: Option<CapTable>,
    /// Rate `ṡ` [1].
    rate: f64,
    /// Rate acceleration `s̈` [1/s].
    rate_dot: f64,
    /// Operator override [1] in [0, 1].
    speed_override: f64,
    hold: Hold,
    /// The rate the certified fallback heads to while it is in use (0: rest).
    fallback: Option<f64>,
}

impl Governor {
    /// At rest at the path's start, no caps, override 1.
    pub(crate) fn new(limits: RateLimits, duration: f64) -> Self {
        Self {
            limits,
            duration,
            caps: None,
            rate: 0.0,
            rate_dot: 0.0,
            speed_override: 1.0,
            hold: Hold::Run,
            fallback: None,
        }
    }

    /// The saved state (allocates a copy of the caps).
    pub(crate) fn state(&self) -> GovernorState {
        // Destructured in full so that a new field cannot be forgotten here.
        let Self { limits, duration: _, caps, rate, rate_dot, speed_override, hold, fallback } = self;
        GovernorState {
            limits: *limits,
            caps: caps.as_ref().map(|c| SpeedCaps { duration: c.duration, caps: c.caps.clone() }),
            rate: *rate,
            rate_dot: *rate_dot,
            speed_override: *speed_override,
            hold: *hold,
            fallback: *fallback,
        }
    }

    /// The governor of a motion lasting `duration` [s] continuing from `state`; fails with the
    /// name of the first invalid field.
    pub(crate) fn from_state(state: GovernorState, duration: f64) -> Result<Self> {
        let GovernorState { limits, caps, rate, rate_dot, speed_override, hold, fallback } = state;
        limits.validate()?;
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(Error::invalid("rate", format!("the governed rate must be finite and >= 0, got {rate}")));
        }
        if !(rate_dot.abs() <= limits.rate_accel * (1.0 + 1e-9)) {
            return Err(Error::invalid(
                "rate_dot",
                format!("the rate acceleration must be within ±rate_accel, got {rate_dot}"),
            ));
        }
        if let Some(level) = fallback.filter(|l| !(l.is_finite() && *l >= 0.0)) {
            return Err(Error::invalid("fallback", format!("must be finite and >= 0, got {level}")));
        }
        let mut governor = Self { rate, rate_dot, hold, fallback, ..Self::new(limits, duration) };
        governor.set_override(speed_override)?;
        if let Some(caps) = caps {
            governor.set_caps(&caps)?;
        }
        Ok(governor)
    }

    /// At rest again, override 1, running; the caps are kept (moved, not copied).
    pub(crate) fn restarted(self) -> Self {
        Self { caps: self.caps, ..Self::new(self.limits, self.duration) }
    }

    pub(crate) fn set_caps(&mut self, caps: &SpeedCaps) -> Result<()> {
        if (caps.duration - self.duration).abs() > 1e-9 * self.duration.max(1.0) {
            return Err(Error::invalid(
                "caps",
                format!("they cover {} s, the motion {} s", caps.duration, self.duration),
            ));
        }
        self.caps = Some(CapTable::new(caps, self.limits.rate_accel));
        Ok(())
    }

    pub(crate) fn set_override(&mut self, fraction: f64) -> Result<()> {
        if !(0.0..=1.0).contains(&fraction) {
            return Err(Error::invalid("override", format!("must be in [0, 1], got {fraction}")));
        }
        self.speed_override = fraction;
        Ok(())
    }

    pub(crate) fn speed_override(&self) -> f64 {
        self.speed_override
    }

    pub(crate) fn hold(&self) -> Hold {
        self.hold
    }

    pub(crate) fn set_hold(&mut self, hold: Hold) {
        if hold == Hold::Run && self.hold != Hold::Run {
            // The stop's fallback (rest) is not the governed rate's: certify afresh.
            self.fallback = None;
        }
        self.hold = hold;
    }

    /// Rate `ṡ` [1].
    pub(crate) fn rate(&self) -> f64 {
        self.rate
    }

    /// Rate acceleration `s̈` [1/s].
    pub(crate) fn rate_dot(&self) -> f64 {
        self.rate_dot
    }

    /// Whether the rate is at rest (`ṡ = s̈ = 0`).
    pub(crate) fn at_rest(&self) -> bool {
        self.rate == 0.0 && self.rate_dot == 0.0
    }

    /// The profile of a stop from the current state: its duration [s] and distance [s].
    pub(crate) fn braking(&self) -> (f64, f64) {
        let p = self.limits.profile(self.rate, self.rate_dot, 0.0);
        (p.duration(), p.distance())
    }

    /// Time [s] from `s` [s] to the end if the rate heads to `decision` [1] times the override,
    /// below the lowest cap ahead, and stops at the last instant, as [`Governor::advance`] does
    /// with no new decision: exact without caps or under uniform caps, an upper bound under caps
    /// that vary (the rate is never held below the lowest cap ahead); `+inf` at override 0.
    pub(crate) fn arrival(&self, s: f64, decision: f64) -> f64 {
        let mut v = decision * self.speed_override;
        if let Some(caps) = &self.caps {
            v = v.min(caps.lowest_ahead(s));
        }
        self.time_to_end(self.duration - s, v)
    }

    /// A lower bound [s] of the time from `s` [s] to the end at the fastest `max_rate` [1] allows
    /// (times the override): the time-optimal stop-at-the-end profile below the highest cap
    /// ahead, or every cell ahead at its cap, whichever is longer (exact under uniform caps).
    pub(crate) fn fastest(&self, s: f64, max_rate: f64) -> f64 {
        let v = max_rate * self.speed_override;
        // A motion at rest this close to the end has finished (`settle`); near rest the time to
        // cover a distance grows as its cube root, so rounding of `s` must not count.
        let remaining = self.duration - s - END_SNAP * self.duration.max(1.0);
        let Some(caps) = &self.caps else {
            return self.time_to_end(remaining, v);
        };
        let profile = self.time_to_end(remaining, v.min(caps.highest_ahead(s)));
        let cell = caps.duration / caps.caps.len() as f64;
        let first = caps.cell(s);
        let capped: f64 = caps.caps[first..]
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let start = ((first + i) as f64 * cell).max(s);
                let end = ((first + i + 1) as f64 * cell).min(self.duration);
                (end - start).max(0.0) / c.min(v)
            })
            .sum();
        profile.max(capped)
    }

    /// Time [s] to cover `remaining` [s] of the path from the current state if the rate heads to
    /// `v` [1] along the profile and stops at the last instant from which the stop still ends at
    /// the path's end (`+inf` if `v` is not > 0). With `|s̈| ≤ rate_accel`, `|s⃛| ≤ rate_jerk` and `ṡ ≤ v`
    /// this is the time-optimal motion to rest at the end (the bang-bang profile of the position
    /// problem of online trajectory generation), so it is also a lower bound.
    fn time_to_end(&self, remaining: f64, v: f64) -> f64 {
        if !(v > 0.0) {
            return f64::INFINITY;
        }
        let (reach, brake) = (self.limits.profile(self.rate, self.rate_dot, v), self.limits.profile(v, 0.0, 0.0));
        let cruise = remaining - reach.distance() - brake.distance();
        if cruise >= 0.0 {
            return reach.duration() + cruise / v + brake.duration();
        }
        // Too short to reach `v`: the stop starts part-way along the reach, where its rest point
        // (non-decreasing along the reach) meets the path's end.
        let stop_at = |t: f64| {
            let x = reach.at(t);
            (x.ds, self.limits.profile(x.rate, x.rate_dot, 0.0))
        };
        let switch = last_inside(reach.duration(), |t| {
            let (ds, stop) = stop_at(t);
            ds + stop.distance() <= remaining
        });
        switch + stop_at(switch).1.duration()
    }

    /// Moves the rate on by `dt` [s] from original time `s` [s] towards the check's `decision`
    /// [1]; returns the new `s` (`T_orig` once at rest there).
    pub(crate) fn advance(&mut self, s: f64, dt: f64, decision: f64) -> f64 {
        if !(dt > 0.0) {
            return s;
        }
        if self.hold != Hold::Run || self.stops_at_end(s) {
            // The stop profile brakes at least as hard as any certified fallback (its rate is
            // never above theirs at the same s), so it is safe from a certified state.
            let stop = self.limits.profile(self.rate, self.rate_dot, 0.0).at(dt);
            self.fallback = Some(0.0);
            return self.settle(s, s + stop.ds, stop);
        }
        let command = decision * self.speed_override;
        let goal = match &self.caps {
            // The lowest cap the rate passes before it could brake (about ṡ·rate_accel/rate_jerk ahead):
            // heading for it keeps the candidate certified along decreasing caps.
            Some(caps) => {
                command.min(caps.lowest_between(s, s + self.rate * self.limits.rate_accel / self.limits.rate_jerk))
            }
            None => command,
        };
        let candidate = self.limits.profile(self.rate, self.rate_dot, goal);
        let next = candidate.at(dt);
        if self.certify(s + next.ds, next.rate, next.rate_dot).is_some() {
            self.fallback = None;
            return self.settle(s, s + next.ds, next);
        }
        // Follow the candidate while it stays certified, then the certified fallback (already in
        // use: for the whole tick).
        let switch = if self.fallback.is_some() {
            0.0
        } else {
            last_inside(dt, |t| {
                let x = candidate.at(t);
                self.certify(s + x.ds, x.rate, x.rate_dot).is_some()
            })
        };
        let x = candidate.at(switch);
        let s_x = s + x.ds;
        if switch > 0.0 || self.fallback.is_none() {
            self.fallback = Some(self.certify(s_x, x.rate, x.rate_dot).unwrap_or(0.0));
        }
        let level = self.fallback.unwrap_or(0.0);
        let rest = dt - switch;
        let brake = self.limits.profile(x.rate, x.rate_dot, level);
        let y = brake.at(rest);
        if level == 0.0 || self.ends_in_time(s_x + y.ds, y.rate, y.rate_dot) {
            return self.settle(s, s_x + y.ds, y);
        }
        // The fallback to a cap level would pass the end: come to rest there instead.
        let switch = last_inside(rest, |t| {
            let z = brake.at(t);
            self.ends_in_time(s_x + z.ds, z.rate, z.rate_dot)
        });
        let z = brake.at(switch);
        self.fallback = Some(0.0);
        let w = self.limits.profile(z.rate, z.rate_dot, 0.0).at(rest - switch);
        self.settle(s, s_x + z.ds + w.ds, w)
    }

    /// Takes state `state` at original time `s_new`; keeps `s` monotone and in `[0, T_orig]`, and
    /// puts a rest next to `T_orig` at `T_orig` (the motion has finished once at rest there).
    fn settle(&mut self, s_old: f64, s_new: f64, state: RateState) -> f64 {
        let s = s_new.max(s_old).min(self.duration);
        let at_end = self.duration - s <= END_SNAP * self.duration.max(1.0);
        if at_end && state.rate <= 0.0 {
            // The stop has come to rest: what is left of its profile only undoes rounding (a dip
            // of the rate below 0 and back).
            self.rate = 0.0;
            self.rate_dot = 0.0;
            return self.duration;
        }
        self.rate = state.rate.max(0.0);
        self.rate_dot = state.rate_dot;
        s
    }

    /// The rate level [1] a certified fallback from `(s, rate, rate_dot)` heads to, or `None` if the
    /// state is not certified.
    fn certify(&self, s: f64, rate: f64, rate_dot: f64) -> Option<f64> {
        if !self.ends_in_time(s, rate, rate_dot) {
            return None;
        }
        let Some(caps) = &self.caps else {
            return Some(0.0);
        };
        let level = caps.lowest_ahead(s);
        if level.is_finite() && self.below_caps(caps, s, rate, rate_dot, level) {
            Some(level)
        } else if self.below_caps(caps, s, rate, rate_dot, 0.0) {
            Some(0.0)
        } else {
            None
        }
    }

    /// Whether the profile from `(s, rate, rate_dot)` to the rest comes to rest by `T_orig`.
    fn ends_in_time(&self, s: f64, rate: f64, rate_dot: f64) -> bool {
        let end = self.duration + SLACK * self.duration.max(1.0);
        // Far from the end, a bound does: the rate stays below its peak v̂, and the stop takes at
        // most |s̈|/rate_jerk (s̈ to 0) plus v̂/rate_accel + rate_accel/rate_jerk (from v̂ at rest acceleration).
        let RateLimits { rate_accel: a_max, rate_jerk: jerk } = self.limits;
        let peak = self.peak(rate, rate_dot);
        if s + peak * (rate_dot.abs() / jerk + peak / a_max + a_max / jerk) <= end {
            return true;
        }
        s + self.limits.profile(rate, rate_dot, 0.0).distance() <= end
    }

    /// Whether the stop from the current state at `s` [s] comes to rest at the end (within
    /// `END_SNAP`): then only the stop is left. A rising candidate would creep on within the end's
    /// slack for tens of µs (near rest a distance d takes ~(d/jerk)^(1/3)), which no plan counts.
    fn stops_at_end(&self, s: f64) -> bool {
        let short = self.duration - END_SNAP * self.duration.max(1.0);
        let RateLimits { rate_accel: a_max, rate_jerk: jerk } = self.limits;
        let (rate, rate_dot) = (self.rate, self.rate_dot);
        let peak = self.peak(rate, rate_dot);
        // The stop covers at most the bound of `ends_in_time`.
        if s + peak * (rate_dot.abs() / jerk + peak / a_max + a_max / jerk) < short {
            return false;
        }
        s + self.limits.profile(rate, rate_dot, 0.0).distance() >= short
    }

    /// The largest rate [1] ahead if the acceleration goes to 0 as fast as allowed.
    fn peak(&self, rate: f64, rate_dot: f64) -> f64 {
        let a = rate_dot.max(0.0);
        rate + a * a / (2.0 * self.limits.rate_jerk)
    }

    /// Whether the profile from `(s, rate, rate_dot)` to `level` (≤ every cap ahead), then holding
    /// `level`, stays below the caps. Its rate is at most its peak `v̂` up to `x*`, and from `x*`
    /// on it falls with `|s̈| ≤ rate_accel` to `level` at `s_end`, so `ṡ(x)² ≤ level² + 2·rate_accel·(s_end
    /// − x)`; both parts are checked against the caps (the second through `rest_by`).
    fn below_caps(&self, caps: &CapTable, s: f64, rate: f64, rate_dot: f64, level: f64) -> bool {
        if self.peak(rate, rate_dot) <= level {
            // The profile rises to `level` and never exceeds it: below every cap ahead.
            return true;
        }
        let p = self.limits.profile(rate, rate_dot, level);
        let end = s + p.distance();
        let peak = p.peak_rate();
        let tol = 1.0 + SLACK;
        if p.rising() {
            return peak <= tol * caps.lowest_between(s, end);
        }
        let x = (end - (peak * peak - level * level) * caps.half_inv_rate_accel).max(s);
        peak <= tol * caps.lowest_between(s, x)
            && end + level * level * caps.half_inv_rate_accel <= caps.rest_by(x) + SLACK * self.duration.max(1.0)
    }

    /// A bound on the time [s] from `s` to the end if every future decision is at least
    /// `slowest_decision` [1] and the override stays: the rate then stays at or above the floor
    /// `u = min(slowest_decision·override, lowest cap ahead)` once it has reached it (every goal
    /// and every fallback level is ≥ u), except for the final stop.
    pub(crate) fn remaining_bound(&self, s: f64, slowest_decision: f64) -> f64 {
        if self.hold != Hold::Run {
            return f64::INFINITY;
        }
        let mut floor = slowest_decision * self.speed_override;
        if let Some(caps) = &self.caps {
            floor = floor.min(caps.lowest_ahead(s));
        }
        if !(floor > 0.0) {
            return f64::INFINITY;
        }
        let (rate, rate_dot, l) = (self.rate, self.rate_dot, self.limits);
        let settled = rate + rate_dot * rate_dot.abs() / (2.0 * l.rate_jerk);
        let reach = if rate < floor || settled < floor { l.profile(rate, rate_dot, floor).duration() } else { 0.0 };
        let stop = l.profile(floor, 0.0, 0.0).duration() + l.rate_accel / l.rate_jerk;
        reach + (self.duration - s) / floor + stop
    }
}

/// The last instant in `[0, span]` [s] found inside by bisection, given that `inside(0)` (0 if not).
fn last_inside(span: f64, inside: impl Fn(f64) -> bool) -> f64 {
    if !inside(0.0) {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, span);
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if inside(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}
