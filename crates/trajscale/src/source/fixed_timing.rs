//! No time scaling: the path at its own timing (also the source of offline-retimed paths).

use super::{ReferenceSource, SourceSample};
use crate::metric::{ErrorMetric, TaskMap};
use crate::path::Path;
use crate::tracking::Reference;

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
