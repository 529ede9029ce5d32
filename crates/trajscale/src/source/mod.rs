//! Reference sources: the timing laws that turn clock time and the measured state into the
//! controller's reference, once per tick. A fixed timing, the error-based scaler (with or without
//! the nearest-point modification) and the baselines a user would otherwise pick: Hollerbach's
//! offline uniform time scaling (1984) and torque-limited on-line scaling in the manner of Dahl &
//! Nielsen (1990), both assuming the torque limits and the dynamics are known.

mod error_scaling;
mod fixed_timing;
mod hollerbach;
mod torque_limited;

pub use error_scaling::ErrorScaling;
pub use fixed_timing::FixedTiming;
pub use hollerbach::{hollerbach_rate, retime_uniform};
pub use torque_limited::{
    TorqueLimited, TorqueLimitedConfig, DEFAULT_GAIN, DEFAULT_MAX_RATE, DEFAULT_MIN_RATE, DEFAULT_PROFILE_SAMPLES,
};

use crate::speed_aware::SpeedEstimate;
use crate::tracking::Reference;

/// What a reference source reports at a tick besides the reference itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceSample {
    /// Original time `s` [s].
    pub s: f64,
    /// Rate `ds/dt` [1].
    pub rate: f64,
    /// Current travel time [s].
    pub travel_time: f64,
    /// Tracking error [%] of the measured state against this tick's reference (NaN if the
    /// measurement is not finite). A source with checks may report a check's own error at the
    /// tick it fires ([`ErrorScaling`]: under the nearest-point modification, against the nearest
    /// path point, where the reference then moves).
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
    /// The speed-aware policy's estimate after the last check, for a source that has one.
    fn estimate(&self) -> Option<SpeedEstimate> {
        None
    }
}
