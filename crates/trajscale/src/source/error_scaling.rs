//! The error-based on-line scaler (optionally with the nearest-point modification) as a source.

use super::{ReferenceSource, SourceSample};
use crate::metric::TaskMap;
use crate::path::Path;
use crate::speed_aware::SpeedEstimate;
use crate::tracking::{Reference, TrackingScaler};

/// The error-based on-line scaler (optionally with the nearest-point modification).
///
/// The reported error is the check's own at a tick whose check fires (under the nearest-point
/// modification: against the nearest path point, where the reference then moves) and, between
/// checks, the error against this tick's reference: measuring it costs two task-map calls, where
/// a nearest-point search every tick would cost a search over the path.
#[derive(Debug, Clone)]
pub struct ErrorScaling<P, K> {
    tracking: TrackingScaler<P, K>,
    p: Vec<f64>,
    p_ref: Vec<f64>,
}

impl<P: Path, K: TaskMap> ErrorScaling<P, K> {
    /// Wraps a tracking scaler.
    pub fn new(tracking: TrackingScaler<P, K>) -> Self {
        let dim = tracking.metric().map().dim();
        Self { tracking, p: vec![0.0; dim], p_ref: vec![0.0; dim] }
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
            Some(_) => {
                let metric = self.tracking.metric();
                metric.map().point(q, &mut self.p);
                metric.map().point(&out.q, &mut self.p_ref);
                metric.percent(&self.p, &self.p_ref)
            }
            None => f64::NAN,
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

    fn estimate(&self) -> Option<SpeedEstimate> {
        self.tracking.scaler().estimate()
    }
}
