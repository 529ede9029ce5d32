//! The tracking form of the scaler: measured joints in, the reference `q_ref, dq_ref, ddq_ref`
//! of eqs. 13-15 out, with the error measured by an [`ErrorMetric`] at each check.

use crate::error::{check_finite, check_len, Error, Result, Status};
use crate::metric::{ErrorMetric, TaskMap};
use crate::nearest::{NearestConfig, NearestGrid};
use crate::path::Path;
use crate::speed_aware::PathSpeed;
use crate::time_scaler::{Governed, Measurement, Tick, TimeScaler};

/// A reference for the controller, owned by the caller (`len = dof` each).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// Position reference `θ(s)`.
    pub q: Vec<f64>,
    /// Velocity reference `θ'(s)·ṡ` [unit/s].
    pub dq: Vec<f64>,
    /// Acceleration reference `θ''(s)·ṡ² + θ'(s)·s̈` [unit/s²].
    pub ddq: Vec<f64>,
}

impl Reference {
    /// A zeroed reference for `dof` joints.
    pub fn new(dof: usize) -> Self {
        Self { q: vec![0.0; dof], dq: vec![0.0; dof], ddq: vec![0.0; dof] }
    }
}

/// Preallocated buffers of a [`TrackingScaler`].
#[derive(Debug, Clone)]
struct Workspace {
    q: Vec<f64>,
    dq: Vec<f64>,
    ddq: Vec<f64>,
    p_meas: Vec<f64>,
    p_ref: Vec<f64>,
    /// The last nearest point's `s` [s] (NaN: none yet), the next search's first guess.
    last_nearest: f64,
}

/// Path + time scaler + error metric (+ optional nearest-point search): one `update` per tick.
#[derive(Debug, Clone)]
pub struct TrackingScaler<P, K> {
    path: P,
    scaler: TimeScaler,
    metric: ErrorMetric<K>,
    nearest: Option<(NearestConfig, NearestGrid)>,
    ws: Workspace,
    last_error: f64,
}

impl<P: Path, K: TaskMap> TrackingScaler<P, K> {
    /// Combines the parts; the scaler's duration must be the path's, the metric's map must read
    /// the path's joints.
    pub fn new(path: P, scaler: TimeScaler, metric: ErrorMetric<K>, nearest: Option<NearestConfig>) -> Result<Self> {
        let (dof, duration) = (path.dof(), path.duration());
        check_len("error map dof", dof, metric.map().dof())?;
        let given = scaler.config().duration;
        if (given - duration).abs() > 1e-9 * duration.max(1.0) {
            return Err(Error::invalid("duration", format!("the scaler's {given} s is not the path's {duration} s")));
        }
        if nearest.is_some() && scaler.rate_limits().is_some() {
            return Err(Error::invalid("nearest", "cannot be combined with rate limits: it makes the reference jump"));
        }
        let dim = metric.map().dim();
        if dim == 0 {
            return Err(Error::invalid("dim", "the error map's point needs at least one coordinate"));
        }
        let mut ws = Workspace {
            q: vec![0.0; dof],
            dq: vec![0.0; dof],
            ddq: vec![0.0; dof],
            p_meas: vec![0.0; dim],
            p_ref: vec![0.0; dim],
            last_nearest: f64::NAN,
        };
        let nearest = match nearest {
            Some(cfg) => {
                cfg.validate()?;
                let grid = NearestGrid::build(duration, cfg.samples, dim, |s, out| {
                    path.eval(s, &mut ws.q, &mut ws.dq, &mut ws.ddq);
                    metric.map().point(&ws.q, out);
                })?;
                Some((cfg, grid))
            }
            None => None,
        };
        Ok(Self { path, scaler, metric, nearest, ws, last_error: f64::NAN })
    }

    /// The path.
    pub fn path(&self) -> &P {
        &self.path
    }

    /// The time scaler (rate, offset, travel time, finished).
    pub fn scaler(&self) -> &TimeScaler {
        &self.scaler
    }

    /// The error metric.
    pub fn metric(&self) -> &ErrorMetric<K> {
        &self.metric
    }

    /// Error [%] measured at the last check (NaN before the first).
    pub fn last_error(&self) -> f64 {
        self.last_error
    }

    /// Back to the start of the motion.
    pub fn reset(&mut self) {
        self.scaler.reset();
        self.restore(f64::NAN, f64::NAN);
    }

    /// `s` [s] of the last nearest point found (NaN: none yet), the next search's first guess.
    pub fn last_nearest(&self) -> f64 {
        self.ws.last_nearest
    }

    /// Restores what [`TrackingScaler::last_error`] and [`TrackingScaler::last_nearest`] returned,
    /// to resume a saved motion exactly (with the scaler's own state, see `TimeScaler::from_state`).
    pub fn restore(&mut self, last_error: f64, last_nearest: f64) {
        self.last_error = last_error;
        self.ws.last_nearest = last_nearest;
    }

    /// Advances to clock time `t` [s] with measured joint positions `q` (`len = dof`) and writes
    /// this tick's reference into `out`. Non-finite measurements count as a large error.
    pub fn update(&mut self, t: f64, q: &[f64], out: &mut Reference) -> Result<Tick> {
        check_len("q", self.path.dof(), q.len())?;
        self.step(t, Measured::Joints(q), out)
    }

    /// Like [`TrackingScaler::update`], with the measured task-space point `p` (`len = dim`)
    /// given by the caller (e.g. from an external sensor) instead of mapped from joints.
    pub fn update_with_point(&mut self, t: f64, p: &[f64], out: &mut Reference) -> Result<Tick> {
        check_len("p", self.metric.map().dim(), p.len())?;
        self.step(t, Measured::Point(p), out)
    }

    /// The error [%] of measured joints `q` (`len = dof`) against the reference at `s_c` [s], or
    /// under the nearest-point modification against the nearest path point, and that point's `s`.
    pub fn measure(&mut self, s_c: f64, q: &[f64]) -> Result<Measurement> {
        check_len("q", self.path.dof(), q.len())?;
        self.metric.map().point(q, &mut self.ws.p_meas);
        Ok(measure(&self.path, &self.metric, self.nearest.as_ref(), &mut self.ws, s_c).0)
    }

    /// The error [%] of measured point `p` against the reference at `s_c` [s], or under the
    /// nearest-point modification against the nearest path point, and that point's `s`.
    pub fn measure_point(&mut self, s_c: f64, p: &[f64]) -> Result<Measurement> {
        check_len("p", self.metric.map().dim(), p.len())?;
        self.ws.p_meas.copy_from_slice(p);
        Ok(measure(&self.path, &self.metric, self.nearest.as_ref(), &mut self.ws, s_c).0)
    }

    fn step(&mut self, t: f64, measured: Measured<'_>, out: &mut Reference) -> Result<Tick> {
        let dof = self.path.dof();
        check_len("out.q", dof, out.q.len())?;
        check_len("out.dq", dof, out.dq.len())?;
        check_len("out.ddq", dof, out.ddq.len())?;
        let (path, metric, nearest, ws) = (&self.path, &self.metric, self.nearest.as_ref(), &mut self.ws);
        let mut error = self.last_error;
        let tick = self.scaler.update_along(t, |s_c| {
            // The measured point is needed only when a check fires.
            match measured {
                Measured::Joints(q) => metric.map().point(q, &mut ws.p_meas),
                Measured::Point(p) => ws.p_meas.copy_from_slice(p),
            }
            let (m, speed) = measure(path, metric, nearest, ws, s_c);
            error = m.error;
            (m, speed)
        });
        self.last_error = error;
        write_reference(&self.path, &tick, out)?;
        Ok(tick)
    }
}

/// The governor's operations act on the tracker's own time scaler.
impl<P: Path, K: TaskMap> Governed for TrackingScaler<P, K> {
    fn time_scaler(&self) -> &TimeScaler {
        &self.scaler
    }
    fn time_scaler_mut(&mut self) -> &mut TimeScaler {
        &mut self.scaler
    }
}

/// What the caller measured this tick (lengths already checked).
#[derive(Clone, Copy)]
enum Measured<'a> {
    /// Joint positions, mapped by the metric's task map.
    Joints(&'a [f64]),
    /// The task-space point itself.
    Point(&'a [f64]),
}

/// The reference of eqs. 13-15 at this tick; zero velocity and acceleration once finished.
/// Fails if it is not finite (a path's derivatives times extreme rates can overflow).
fn write_reference(path: &impl Path, tick: &Tick, out: &mut Reference) -> Result<()> {
    path.eval(tick.s, &mut out.q, &mut out.dq, &mut out.ddq);
    let (rate, rate_dot) = if tick.status == Status::Finished { (0.0, 0.0) } else { (tick.rate, tick.rate_dot) };
    for (dq, ddq) in out.dq.iter_mut().zip(out.ddq.iter_mut()) {
        *ddq = *ddq * rate * rate + *dq * rate_dot;
        *dq *= rate;
    }
    check_finite("q_ref", &out.q)?;
    check_finite("dq_ref", &out.dq)?;
    check_finite("ddq_ref", &out.ddq)
}

/// The error of `ws.p_meas` against the path at `s_c`, or at the nearest point in the window,
/// and how fast the path moves at the point measured against.
fn measure<P: Path, K: TaskMap>(
    path: &P,
    metric: &ErrorMetric<K>,
    nearest: Option<&(NearestConfig, NearestGrid)>,
    ws: &mut Workspace,
    s_c: f64,
) -> (Measurement, PathSpeed) {
    let Workspace { q, dq, ddq, p_meas, p_ref, last_nearest } = ws;
    let mut point_at = |s: f64, out: &mut [f64]| {
        path.eval(s, q, dq, ddq);
        metric.map().point(q, out);
    };
    let s_used = match nearest {
        Some((cfg, grid)) if p_meas.iter().all(|v| v.is_finite()) => {
            let lo = (s_c - cfg.back).max(0.0);
            let hi = (s_c + cfg.ahead).min(path.duration());
            let s = grid.nearest_s(p_meas, lo, hi, *last_nearest, |s| {
                point_at(s, p_ref);
                crate::metric::distance(p_ref, p_meas).powi(2)
            });
            *last_nearest = s;
            Some(s)
        }
        _ => None,
    };
    point_at(s_used.unwrap_or(s_c), p_ref);
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let speed = PathSpeed { velocity: norm(dq), acceleration: norm(ddq) };
    (Measurement { error: metric.percent(p_meas, p_ref), s_c: s_used }, speed)
}
