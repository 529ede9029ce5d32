//! trajscale: tracking-error based on-line trajectory time scaling for robot manipulators
//! (Szádeczky-Kardoss & Kiss, INES 2006). Real-time safe: no allocation after construction.
#![doc = include_str!("../../../README.md")]
// `!(x > 0.0)` rejects NaN as well as non-positive values: the validation relies on it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Units are written in brackets (`[s]`, `[N·m]`), which rustdoc would read as links.
#![allow(rustdoc::broken_intra_doc_links)]
#![warn(missing_docs)]

pub mod baselines;
pub mod controller;
mod error;
mod governor;
mod metric;
mod nearest;
pub mod path;
mod rate_profile;
pub mod robot;
pub mod sim;
mod time_scaler;
mod tracking;

pub use controller::{ComputedTorque, ControllerConfig};
pub use error::{Error, Result, Status};
pub use governor::{FactorUnit, Progress, RateLimits, SpeedCaps, StopReport};
pub use metric::{distance, ErrorMetric, JointSpace, TaskMap};
pub use nearest::{NearestConfig, NearestGrid};
pub use path::{Boundary, Path, PiecewisePath};
pub use rate_profile::{RateProfile, RateState};
pub use robot::{forward_dynamics, inverse_dynamics, ArmCom, Dynamics, PaperTask, PositioningTool};
pub use time_scaler::{Measurement, Mode, Policy, ScalerConfig, Tick, TimeScaler, CHECK_SLACK};
pub use tracking::{Reference, TrackingScaler};
