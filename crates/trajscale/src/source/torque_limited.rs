//! Torque-limited on-line time scaling in the manner of Dahl & Nielsen (1990): the path
//! parameter `s` and its rate `ṡ` are states, and at every tick the path acceleration `s̈` is
//! chosen so that the torque the computed-torque controller is about to apply stays within
//! reduced limits.
//!
//! # The torque as a function of `s̈`
//!
//! With the reference `q_ref = θ(s)`, `q̇_ref = θ'(s)·ṡ`, `q̈_ref = θ''(s)·ṡ² + θ'(s)·s̈`, the
//! controller ([`crate::ComputedTorque`]) applies `τ = M̂(q)·(q̈_ref + v + K_i·∫e) + ĥ(q, q̇)` with
//! `v = K_p·e + K_d·ė`, `e = θ(s) − q`, `ė = θ'(s)·ṡ − q̇`. The source sees `M̂`, `ĥ` (the
//! controller's nominal model), `K_p`, `K_d` and the measured `(q, q̇)`, but not the integral
//! `∫e`, which lives in the controller: it is left out, so the prediction is
//! `τ = α·s̈ + β`, `α = M̂·θ'`, `β = M̂·(θ''·ṡ² + v) + ĥ`, and the `margin` is what the integral
//! and any model error may use.
//!
//! # The speed-limit curve (offline)
//!
//! Choosing `s̈` from the current torque alone is myopic: where a joint must brake the path's
//! own motion (`θ''·ṡ²` near a limit) while its `α_i` passes through 0, no `s̈` helps and only a
//! lower `ṡ` reached *before* would have (the paper's task run in 1 s instead of 2 s has such a
//! point). So, as the paper's Section II-B describes for these methods, the torque bounds are
//! also turned into a bound on the path speed, `ṡ ≤ V(s)`, computed once in
//! [`TorqueLimited::new`] on `profile_samples` uniform points `s_k` (spacing `Δ`) for the
//! nominal model at zero tracking error, where `τ_i = α_i·s̈ + a_i·ṡ² + v_i·ṡ + g_i` with
//! [`torque_coefficients`]' `a, v, g`, and the limits `L_i = (1 − profile_slack)·(1 − margin)·τ_max,i`
//! (a little below the on-line ones, see below). Going backwards from
//! `V(T_orig) = max_rate`, `V(s_k)` is the end of the connected set of speeds from 0 at which
//!
//! - every joint with `α_i = 0` keeps `|a_i·ṡ² + v_i·ṡ + g_i| ≤ L_i`;
//! - the per-joint `s̈` intervals overlap, pairwise `lo_i(ṡ) ≤ hi_j(ṡ)` with
//!   `lo_i = −L_i/|α_i| − f_i/α_i`, `hi_i = L_i/|α_i| − f_i/α_i`, `f_i = a_i·ṡ² + v_i·ṡ + g_i`;
//! - the slowest admissible `s̈` reaches the next point below its limit,
//!   `ṡ² + 2Δ·lo_i(ṡ) ≤ V(s_{k+1})²` for every joint (a backward reachability pass);
//!
//! each a quadratic in `ṡ` solved exactly by its first positive exit, as in
//! [`super::hollerbach_rate`]. A static torque beyond its allowed limit at a point makes the
//! path untrackable and [`TorqueLimited::new`] fails (naming `torque_limits`). The curve ignores the
//! torque between its points and the feedback. A motion that follows it exactly brakes at the
//! very edge of what the limits allow, so the smallest deviation leaves it just above the curve,
//! from where braking no longer suffices: hence `profile_slack` (default 5 %), which leaves the
//! on-line choice room below its own limits (on the paper's task run in 0.6 to 1.2 s, margins
//! 2-10 %, exact model: no saturation with a slack ≥ 2 %, some with 0). It can be switched off
//! (`speed_limit = false`) to get the purely myopic scheme.
//!
//! # Choosing `s̈`
//!
//! 1. Rate window: `ṡ` is kept in `[min_rate, max_rate]` (so the motion always ends and never
//!    runs faster than `max_rate` times nominal), i.e. over one control `period`
//!    `s̈ ∈ W = [(min_rate − ṡ)/period, (max_rate − ṡ)/period]`. This is a hard bound: it wins
//!    over the torque limits.
//! 2. Torque interval: each joint `i` with `α_i ≠ 0` and a finite limit gives the interval of
//!    `s̈` with `|α_i·s̈ + β_i| ≤ (1 − margin)·τ_max,i`; `I` is their intersection. A joint with
//!    `α_i = 0` (e.g. at the path's rest points) cannot be helped by `s̈` and is left out.
//! 3. Wish: `s̈_des = gain·(1 − ṡ)` drives the rate back to the nominal `1`, lowered to
//!    `(V(s + ṡ·period) − ṡ)/period` so that `ṡ` stays below the speed-limit curve.
//! 4. If `I ∩ W` is not empty, `s̈ = clamp(s̈_des, I ∩ W)` (below the curve if the torque allows,
//!    else braking as hard as it allows). Otherwise (the limits cannot all be
//!    met, e.g. `ṡ` is already too high for a curve, or a large error makes the feedback ask
//!    for more than the limits) `s̈` minimizes the largest relative excess
//!    `max_i (|α_i·s̈ + β_i| − L_i)/L_i` over `W`, exactly: that function is convex and
//!    piecewise linear, its minimum is where a rising and a falling line meet, and every such
//!    pair is tried (at most `dof²` candidates).
//!
//! `(s, ṡ)` is then integrated exactly for constant `s̈` over the actual clock step (the rate
//! held at a bound of the window once it reaches it), `s` clamped to `[0, T_orig]`. Once `s`
//! reaches `T_orig` the source is finished: the reference is the end point with zero velocity
//! and acceleration and the reported rate is `0`.
//!
//! Non-finite measurements (a failed sensor) are replaced by the last finite ones (at the start:
//! the path's first point at rest), so every output stays finite; the reported error is then
//! measured from those held values.

use super::hollerbach::first_exit;
use super::{ReferenceSource, SourceSample};
use crate::controller::PidConfig;
use crate::error::{check_len, check_non_negative, check_positive, Error, Result};
use crate::metric::{ErrorMetric, TaskMap};
use crate::path::Path;
use crate::robot::{torque_coefficients, Dynamics};
use crate::tracking::Reference;

/// Default gain of the rate's return to nominal, `s̈_des = gain·(1 − ṡ)` [1/s].
pub const DEFAULT_GAIN: f64 = 10.0;
/// Default lowest rate `ṡ` [1].
pub const DEFAULT_MIN_RATE: f64 = 0.05;
/// Default highest rate `ṡ` [1] (the path's own timing: this baseline only slows down).
pub const DEFAULT_MAX_RATE: f64 = 1.0;
/// Default number of points of the speed-limit curve.
pub const DEFAULT_PROFILE_SAMPLES: usize = 2001;
/// Default extra reduction of the limits for the speed-limit curve [1].
pub const DEFAULT_PROFILE_SLACK: f64 = 0.05;

/// Settings of a [`TorqueLimited`] source (every vector `len = dof`).
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueLimitedConfig {
    /// Actuator limits `τ_max` [N or N·m] (> 0, `f64::INFINITY` for none).
    pub torque_limits: Vec<f64>,
    /// Fraction of each limit kept free for the feedback, in `[0, 1)`:
    /// `τ_allowed = (1 − margin)·τ_max` [1].
    pub margin: f64,
    /// The controller's proportional gains `K_p` [1/s²] (≥ 0).
    pub kp: Vec<f64>,
    /// The controller's derivative gains `K_d` [1/s] (≥ 0).
    pub kd: Vec<f64>,
    /// Gain of the rate's return to nominal, `s̈_des = gain·(1 − ṡ)` [1/s] (≥ 0).
    pub gain: f64,
    /// Lowest rate `ṡ` [1], in `(0, 1]`; the motion ends by `T_orig / min_rate`.
    pub min_rate: f64,
    /// Highest rate `ṡ` [1] (finite, ≥ 1).
    pub max_rate: f64,
    /// Control period [s] (> 0): the step over which the rate window is enforced.
    pub period: f64,
    /// Keep `ṡ` below the offline speed-limit curve (see the module docs); `false` gives the
    /// purely myopic scheme.
    pub speed_limit: bool,
    /// Points of the speed-limit curve, uniform over `[0, T_orig]` (≥ 2).
    pub profile_samples: usize,
    /// Extra reduction of the limits for the speed-limit curve, in `[0, 1)`: the curve is
    /// computed for `(1 − profile_slack)·(1 − margin)·τ_max` [1], so that a motion along it
    /// leaves the on-line choice some room below the allowed torque.
    pub profile_slack: f64,
}

impl TorqueLimitedConfig {
    /// Limits and `K_p`, `K_d` from the computed-torque controller's configuration, with `margin` [1] and the
    /// control `period` [s]; gain [`DEFAULT_GAIN`], rates [`DEFAULT_MIN_RATE`] to
    /// [`DEFAULT_MAX_RATE`]. Not validated here: [`TorqueLimited::new`] does.
    pub fn from_controller(controller: &PidConfig, margin: f64, period: f64) -> Self {
        Self {
            torque_limits: controller.torque_limits.clone(),
            margin,
            kp: controller.kp.clone(),
            kd: controller.kd.clone(),
            gain: DEFAULT_GAIN,
            min_rate: DEFAULT_MIN_RATE,
            max_rate: DEFAULT_MAX_RATE,
            period,
            speed_limit: true,
            profile_samples: DEFAULT_PROFILE_SAMPLES,
            profile_slack: DEFAULT_PROFILE_SLACK,
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.torque_limits.len()
    }

    /// Checks lengths (all equal, ≥ 1) and ranges; the error names the first bad field.
    pub fn validate(&self) -> Result<()> {
        let n = self.dof();
        if n == 0 {
            return Err(Error::invalid("torque_limits", "needs at least one joint"));
        }
        if let Some(bad) = self.torque_limits.iter().find(|l| l.is_nan() || **l <= 0.0) {
            return Err(Error::invalid("torque_limits", format!("must be > 0, got {bad}")));
        }
        for (field, v) in [("kp", &self.kp), ("kd", &self.kd)] {
            check_len(field, n, v.len())?;
            check_non_negative(field, v)?;
        }
        if !(self.margin >= 0.0 && self.margin < 1.0) {
            return Err(Error::invalid("margin", format!("must be in [0, 1), got {}", self.margin)));
        }
        if !(self.gain >= 0.0 && self.gain.is_finite()) {
            return Err(Error::invalid("gain", format!("must be finite and ≥ 0, got {}", self.gain)));
        }
        if !(self.min_rate > 0.0 && self.min_rate <= 1.0) {
            return Err(Error::invalid("min_rate", format!("must be in (0, 1], got {}", self.min_rate)));
        }
        if !(self.max_rate >= 1.0 && self.max_rate.is_finite()) {
            return Err(Error::invalid("max_rate", format!("must be finite and ≥ 1, got {}", self.max_rate)));
        }
        check_positive("period", self.period)?;
        if !(self.profile_slack >= 0.0 && self.profile_slack < 1.0) {
            return Err(Error::invalid("profile_slack", format!("must be in [0, 1), got {}", self.profile_slack)));
        }
        if self.profile_samples < 2 {
            return Err(Error::TooFewPoints { field: "profile_samples", min: 2, got: self.profile_samples });
        }
        Ok(())
    }
}

/// Preallocated buffers (each `len = dof`, `mass` `dof²`).
#[derive(Debug, Clone)]
struct Buffers {
    q_held: Vec<f64>,
    dq_held: Vec<f64>,
    theta: Vec<f64>,
    dtheta: Vec<f64>,
    ddtheta: Vec<f64>,
    mass: Vec<f64>,
    bias: Vec<f64>,
    /// Feedforward and feedback acceleration without `s̈`: `θ''·ṡ² + v`.
    accel: Vec<f64>,
    alpha: Vec<f64>,
    beta: Vec<f64>,
    /// Allowed `|τ_i|`, `(1 − margin)·τ_max,i`.
    allowed: Vec<f64>,
    p: Vec<f64>,
    p_ref: Vec<f64>,
}

/// Torque-limited on-line scaling of a path `P` for a computed-torque controller whose nominal
/// model is `D`, reporting the error of an [`ErrorMetric<K>`]; see the module docs. Holds every
/// buffer it needs, so [`ReferenceSource::step`] allocates nothing.
#[derive(Debug, Clone)]
pub struct TorqueLimited<P, D, K> {
    path: P,
    model: D,
    metric: ErrorMetric<K>,
    config: TorqueLimitedConfig,
    /// Path parameter (original time) `s` [s].
    s: f64,
    /// Rate `ṡ` [1].
    rate: f64,
    /// Path acceleration `s̈` chosen at the last tick [1/s].
    rate_dot: f64,
    /// Clock time of the last tick [s].
    t_last: Option<f64>,
    /// Clock time at which `s` reached `T_orig` [s].
    finished_at: Option<f64>,
    /// Speed-limit curve `V(s_k)` [1] at uniform `s_k` (all `max_rate` if switched off).
    limit_curve: Vec<f64>,
    buf: Buffers,
}

impl<P: Path, D: Dynamics, K: TaskMap> TorqueLimited<P, D, K> {
    /// A source on `path` for a controller with the nominal `model`, reporting `metric`'s error;
    /// `config` of the same dof (checked, as are `path`'s duration and the metric's dof).
    /// Computes the speed-limit curve (if on); fails with [`Error::InvalidConfig`] naming
    /// `torque_limits` if a static torque of the path exceeds the curve's limits
    /// `(1 − profile_slack)·(1 − margin)·τ_max`.
    pub fn new(path: P, model: D, metric: ErrorMetric<K>, config: TorqueLimitedConfig) -> Result<Self> {
        config.validate()?;
        let n = path.dof();
        check_len("model", n, model.dof())?;
        check_len("config", n, config.dof())?;
        check_len("metric", n, metric.map().dof())?;
        check_positive("duration", path.duration())?;
        let dim = metric.map().dim();
        let zeros = |len: usize| vec![0.0; len];
        let allowed: Vec<f64> = config.torque_limits.iter().map(|l| (1.0 - config.margin) * l).collect();
        let limit_curve = if config.speed_limit {
            let reduced: Vec<f64> = allowed.iter().map(|l| (1.0 - config.profile_slack) * l).collect();
            speed_limit_curve(&path, &model, &reduced, config.max_rate, config.profile_samples)?
        } else {
            vec![config.max_rate; 2]
        };
        let buf = Buffers {
            q_held: zeros(n),
            dq_held: zeros(n),
            theta: zeros(n),
            dtheta: zeros(n),
            ddtheta: zeros(n),
            mass: zeros(n * n),
            bias: zeros(n),
            accel: zeros(n),
            alpha: zeros(n),
            beta: zeros(n),
            allowed,
            p: zeros(dim),
            p_ref: zeros(dim),
        };
        let mut source = Self {
            path,
            model,
            metric,
            config,
            s: 0.0,
            rate: 1.0,
            rate_dot: 0.0,
            t_last: None,
            finished_at: None,
            limit_curve,
            buf,
        };
        source.reset();
        Ok(source)
    }

    /// The path.
    pub fn path(&self) -> &P {
        &self.path
    }

    /// The controller's nominal model used to predict the torque.
    pub fn model(&self) -> &D {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &TorqueLimitedConfig {
        &self.config
    }

    /// Path parameter (original time) `s` [s].
    pub fn s(&self) -> f64 {
        self.s
    }

    /// Rate `ṡ` [1] (kept after the end; the reported rate is then 0).
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// Path acceleration `s̈` chosen at the last tick [1/s] (0 once finished).
    pub fn rate_dot(&self) -> f64 {
        self.rate_dot
    }

    /// Whether `s` has reached `T_orig`.
    pub fn finished(&self) -> bool {
        self.finished_at.is_some()
    }

    /// The speed-limit curve `V(s)` [1] at original time `s` [s] (clamped to `[0, T_orig]`),
    /// linear between its points; `max_rate` everywhere if switched off.
    pub fn speed_limit(&self, s: f64) -> f64 {
        let curve = &self.limit_curve;
        let last = curve.len() - 1;
        let x = if s.is_nan() { 0.0 } else { (s / self.path.duration()).clamp(0.0, 1.0) * last as f64 };
        let k = (x.floor() as usize).min(last - 1);
        let w = x - k as f64;
        (1.0 - w) * curve[k] + w * curve[k + 1]
    }

    /// Advances `(s, ṡ)` by `h` [s] with the held `s̈`, the rate stopping at a window bound.
    fn advance(&mut self, h: f64) {
        let (lo, hi) = (self.config.min_rate, self.config.max_rate);
        let (v, a) = (self.rate, self.rate_dot);
        let end = v + a * h;
        let (ds, rate) = if a > 0.0 && end > hi {
            let tau = ((hi - v) / a).max(0.0);
            (v * tau + 0.5 * a * tau * tau + hi * (h - tau), hi)
        } else if a < 0.0 && end < lo {
            let tau = ((lo - v) / a).max(0.0);
            (v * tau + 0.5 * a * tau * tau + lo * (h - tau), lo)
        } else {
            (v * h + 0.5 * a * h * h, end)
        };
        self.rate = rate.clamp(lo, hi);
        self.s = (self.s + ds.max(0.0)).clamp(0.0, self.path.duration());
    }

    /// Chooses `s̈` [1/s] from the held measurement and the path at `s` (in the buffers).
    fn choose_rate_dot(&mut self) -> f64 {
        let n = self.buf.theta.len();
        let c = &self.config;
        let b = &mut self.buf;
        self.model.mass_matrix(&b.q_held, &mut b.mass);
        self.model.bias(&b.q_held, &b.dq_held, &mut b.bias);
        let v = self.rate;
        for j in 0..n {
            let e = b.theta[j] - b.q_held[j];
            let de = b.dtheta[j] * v - b.dq_held[j];
            b.accel[j] = b.ddtheta[j] * v * v + c.kp[j] * e + c.kd[j] * de;
        }
        for i in 0..n {
            let row = &b.mass[i * n..(i + 1) * n];
            b.alpha[i] = row.iter().zip(&b.dtheta).map(|(m, d)| m * d).sum();
            b.beta[i] = row.iter().zip(&b.accel).map(|(m, a)| m * a).sum::<f64>() + b.bias[i];
        }
        let window = ((c.min_rate - v) / c.period, (c.max_rate - v) / c.period);
        let below_curve = (self.speed_limit(self.s + v * c.period) - v) / c.period;
        let c = &self.config;
        let b = &mut self.buf;
        let wish = clamp((c.gain * (1.0 - v)).min(below_curve), window.0, window.1);
        let (mut lo, mut hi) = window;
        let mut constrained = false;
        for i in 0..n {
            let (a, limit) = (b.alpha[i], b.allowed[i]);
            if a == 0.0 || limit == f64::INFINITY {
                continue;
            }
            constrained = true;
            let (x1, x2) = ((-limit - b.beta[i]) / a, (limit - b.beta[i]) / a);
            lo = lo.max(x1.min(x2));
            hi = hi.min(x1.max(x2));
        }
        let chosen = if !constrained || lo <= hi {
            clamp(wish, lo, hi)
        } else {
            clamp(least_excess(&b.alpha, &b.beta, &b.allowed), window.0, window.1)
        };
        if chosen.is_finite() {
            chosen
        } else {
            wish
        }
    }
}

/// The speed-limit curve `V(s_k)` [1] at `samples` uniform points of `path` (module docs):
/// per point, the first exit of the static, pairwise-overlap and reachability quadratics in `ṡ`,
/// capped at `max_rate`, from the end backwards. `allowed` are the reduced limits [N or N·m].
fn speed_limit_curve<P: Path, D: Dynamics>(
    path: &P,
    model: &D,
    allowed: &[f64],
    max_rate: f64,
    samples: usize,
) -> Result<Vec<f64>> {
    let n = path.dof();
    let duration = path.duration();
    let step = duration / (samples - 1) as f64;
    let zeros = |len: usize| vec![0.0; len];
    let (mut q, mut dq, mut ddq) = (zeros(n), zeros(n), zeros(n));
    let (mut ta, mut tv, mut t0, mut mass) = (zeros(n), zeros(n), zeros(n), zeros(n * n));
    // Per point and joint: [α, a, v, g].
    let mut coef = vec![[0.0; 4]; samples * n];
    for k in 0..samples {
        let s = if k + 1 == samples { duration } else { step * k as f64 };
        path.eval(s, &mut q, &mut dq, &mut ddq);
        torque_coefficients(model, &q, &dq, &ddq, &mut ta, &mut tv, &mut t0)?;
        model.mass_matrix(&q, &mut mass);
        for i in 0..n {
            let alpha: f64 = mass[i * n..(i + 1) * n].iter().zip(&dq).map(|(m, d)| m * d).sum();
            if t0[i].abs() > allowed[i] {
                return Err(Error::invalid(
                    "torque_limits",
                    format!(
                        "joint {i}: the static torque {} at s = {s} s exceeds the allowed {} (τ_max reduced by the margin)",
                        t0[i], allowed[i]
                    ),
                ));
            }
            coef[k * n + i] = [alpha, ta[i], tv[i], t0[i]];
        }
    }
    let mut curve = vec![max_rate; samples];
    for k in (0..samples.saturating_sub(1)).rev() {
        let row = &coef[k * n..(k + 1) * n];
        let next = curve[k + 1] * curve[k + 1];
        let mut limit = max_rate;
        for (i, &[ai, a, v, g]) in row.iter().enumerate() {
            let li = allowed[i];
            if li == f64::INFINITY {
                continue;
            }
            if ai == 0.0 {
                limit = limit.min(first_exit(a, v, g - li)).min(first_exit(-a, -v, -g - li));
                continue;
            }
            // Reachability: ṡ² + 2Δ·lo_i(ṡ) ≤ V(s_{k+1})².
            let r = 2.0 * step / ai;
            limit = limit.min(first_exit(1.0 - r * a, -r * v, -2.0 * step * li / ai.abs() - r * g - next));
            // Overlap with every other joint: lo_i(ṡ) ≤ hi_j(ṡ).
            for (j, &[aj, bj, vj, gj]) in row.iter().enumerate() {
                let lj = allowed[j];
                if j == i || aj == 0.0 || lj == f64::INFINITY {
                    continue;
                }
                let quad = bj / aj - a / ai;
                let lin = vj / aj - v / ai;
                let constant = gj / aj - g / ai - li / ai.abs() - lj / aj.abs();
                limit = limit.min(first_exit(quad, lin, constant));
            }
        }
        curve[k] = limit.max(0.0);
    }
    Ok(curve)
}

/// `x` clamped to `[lo, hi]` without panicking (a NaN bound is ignored; `lo > hi` gives `hi`).
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    x.max(lo).min(hi)
}

/// The `x` minimizing `max_i (|α_i·x + β_i| − L_i)/L_i` over joints with `α_i ≠ 0` and a finite
/// `L_i`: the meeting point of a rising and a falling line with the smallest value (0 if there
/// is no such joint).
fn least_excess(alpha: &[f64], beta: &[f64], allowed: &[f64]) -> f64 {
    let active = |i: usize| alpha[i] != 0.0 && allowed[i] != f64::INFINITY;
    let excess = |x: f64| {
        (0..alpha.len())
            .filter(|i| active(*i))
            .map(|i| ((alpha[i] * x + beta[i]).abs() - allowed[i]) / allowed[i])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let mut best = (f64::INFINITY, 0.0);
    for i in (0..alpha.len()).filter(|i| active(*i)) {
        for j in (0..alpha.len()).filter(|j| active(*j)) {
            // Rising line of i: (|α_i|·x + σ_i·β_i)/L_i − 1; falling line of j: (−|α_j|·x − σ_j·β_j)/L_j − 1.
            let (si, sj) = (alpha[i].signum(), alpha[j].signum());
            let x = -(si * beta[i] / allowed[i] + sj * beta[j] / allowed[j])
                / (alpha[i].abs() / allowed[i] + alpha[j].abs() / allowed[j]);
            let value = excess(x);
            if value < best.0 {
                best = (value, x);
            }
        }
    }
    best.1
}

impl<P: Path, D: Dynamics, K: TaskMap> ReferenceSource for TorqueLimited<P, D, K> {
    fn dof(&self) -> usize {
        self.path.dof()
    }

    fn reset(&mut self) {
        self.s = 0.0;
        self.rate = 1.0;
        self.rate_dot = 0.0;
        self.t_last = None;
        self.finished_at = None;
        let b = &mut self.buf;
        self.path.eval(0.0, &mut b.q_held, &mut b.dtheta, &mut b.ddtheta);
        b.dq_held.fill(0.0);
    }

    fn step(&mut self, t: f64, q: &[f64], dq: &[f64], out: &mut Reference) -> SourceSample {
        let b = &mut self.buf;
        if q.len() == b.q_held.len() && dq.len() == b.dq_held.len() && q.iter().chain(dq).all(|v| v.is_finite()) {
            b.q_held.copy_from_slice(q);
            b.dq_held.copy_from_slice(dq);
        }
        // The clock: advance over the step since the last tick; a clock that goes back or is
        // not finite moves nothing.
        if t.is_finite() {
            match self.t_last {
                Some(last) if t > last => {
                    if self.finished_at.is_none() {
                        self.advance(t - last);
                    }
                    self.t_last = Some(t);
                }
                None => self.t_last = Some(t),
                Some(_) => {}
            }
        }
        let now = self.t_last.unwrap_or(0.0);
        let duration = self.path.duration();
        if self.finished_at.is_none() && self.s >= duration {
            self.finished_at = Some(now);
        }
        let b = &mut self.buf;
        self.path.eval(self.s, &mut b.theta, &mut b.dtheta, &mut b.ddtheta);
        let finished = self.finished_at.is_some();
        if finished {
            self.rate_dot = 0.0;
        } else {
            self.rate_dot = self.choose_rate_dot();
        }
        let (v, a, b) = (self.rate, self.rate_dot, &mut self.buf);
        out.q.copy_from_slice(&b.theta);
        if finished {
            out.dq.fill(0.0);
            out.ddq.fill(0.0);
        } else {
            for j in 0..b.theta.len() {
                out.dq[j] = b.dtheta[j] * v;
                out.ddq[j] = b.ddtheta[j] * v * v + b.dtheta[j] * a;
            }
        }
        self.metric.map().point(&b.q_held, &mut b.p);
        self.metric.map().point(&out.q, &mut b.p_ref);
        let error = self.metric.percent(&b.p, &b.p_ref);
        let travel_time = match self.finished_at {
            Some(at) => at,
            None => now + (duration - self.s) / v.max(self.config.min_rate),
        };
        SourceSample { s: self.s, rate: if finished { 0.0 } else { v }, travel_time, error, finished }
    }
}
