//! The error-based on-line scaler (optionally with the nearest-point modification) as a source.

use super::{ReferenceSource, SourceSample};
use crate::metric::TaskMap;
use crate::path::Path;
use crate::tracking::{Reference, TrackingScaler};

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
