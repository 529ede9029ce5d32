//! Where a simulation's reference comes from: a fixed timing or the error-based scaler.

use crate::metric::{ErrorMetric, TaskMap};
use crate::path::Path;
use crate::tracking::{Reference, TrackingScaler};

/// What a reference source reports at a tick besides the reference itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceSample {
    /// Original time `s` [s].
    pub s: f64,
    /// Rate `ds/dt` [1].
    pub rate: f64,
    /// Current travel time [s].
    pub travel_time: f64,
    /// Tracking error [%] against the reference in use (the one a check at this tick uses).
    pub error: f64,
    /// Whether `s` has reached the path's end.
    pub finished: bool,
}

/// A timing law that turns clock time and the measured state into a reference, once per tick.
pub trait ReferenceSource {
    /// Number of joints.
    fn dof(&self) -> usize;
    /// Back to the start of the motion.
    fn reset(&mut self);
    /// Advances to clock time `t` [s] with the measured joints `q` and velocities `dq`
    /// (`len = dof`, possibly non-finite if a sensor failed) and writes the reference.
    fn step(&mut self, t: f64, q: &[f64], dq: &[f64], out: &mut Reference) -> SourceSample;
}

/// No time scaling: `s = t` on a path (also the source of offline-retimed paths).
#[derive(Debug, Clone)]
pub struct FixedTiming<P, K> {
    path: P,
    metric: ErrorMetric<K>,
    p: Vec<f64>,
    p_ref: Vec<f64>,
}

impl<P: Path, K: TaskMap> FixedTiming<P, K> {
    /// The path run at its own timing, with `metric` for the reported error.
    pub fn new(path: P, metric: ErrorMetric<K>) -> Self {
        let dim = metric.map().dim();
        Self { path, metric, p: vec![0.0; dim], p_ref: vec![0.0; dim] }
    }
}

impl<P: Path, K: TaskMap> ReferenceSource for FixedTiming<P, K> {
    fn dof(&self) -> usize {
        self.path.dof()
    }

    fn reset(&mut self) {}

    fn step(&mut self, t: f64, q: &[f64], _dq: &[f64], out: &mut Reference) -> SourceSample {
        let duration = self.path.duration();
        let s = t.clamp(0.0, duration);
        let finished = s >= duration;
        self.path.eval(s, &mut out.q, &mut out.dq, &mut out.ddq);
        if finished {
            out.dq.fill(0.0);
            out.ddq.fill(0.0);
        }
        self.metric.map().point(q, &mut self.p);
        self.metric.map().point(&out.q, &mut self.p_ref);
        let error = self.metric.percent(&self.p, &self.p_ref);
        SourceSample { s, rate: if finished { 0.0 } else { 1.0 }, travel_time: duration, error, finished }
    }
}

/// The error-based on-line scaler (optionally with the nearest-point modification).
#[derive(Debug, Clone)]
pub struct ErrorScaling<P, K> {
    tracking: TrackingScaler<P, K>,
}

impl<P: Path, K: TaskMap> ErrorScaling<P, K> {
    /// Wraps a tracking scaler.
    pub fn new(tracking: TrackingScaler<P, K>) -> Self {
        Self { tracking }
    }

    /// The tracking scaler inside.
    pub fn tracking(&self) -> &TrackingScaler<P, K> {
        &self.tracking
    }
}

impl<P: Path, K: TaskMap> ReferenceSource for ErrorScaling<P, K> {
    fn dof(&self) -> usize {
        self.tracking.path().dof()
    }

    fn reset(&mut self) {
        self.tracking.reset();
    }

    fn step(&mut self, t: f64, q: &[f64], _dq: &[f64], out: &mut Reference) -> SourceSample {
        // Sizes are the simulator's own and match by construction; a failure leaves `out` as is.
        let tick = self.tracking.update(t, q, out).ok();
        let error = match tick {
            Some(tick) if tick.checked => self.tracking.last_error(),
            _ => {
                let s = self.tracking.scaler().s();
                self.tracking.measure(s, q).map_or(f64::NAN, |m| m.error)
            }
        };
        let scaler = self.tracking.scaler();
        SourceSample {
            s: scaler.s(),
            rate: scaler.rate(),
            travel_time: scaler.travel_time(),
            error,
            finished: scaler.finished(),
        }
    }
}
