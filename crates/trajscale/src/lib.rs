//! trajscale: tracking-error based on-line trajectory time scaling for robot manipulators
//! (Szádeczky-Kardoss & Kiss, INES 2006). Real-time safe: no allocation after construction.
#![doc = include_str!("../README.md")]
// `!(x > 0.0)` rejects NaN as well as non-positive values: the validation relies on it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Units are written in brackets (`[s]`, `[N·m]`), which rustdoc would read as links.
#![allow(rustdoc::broken_intra_doc_links)]
#![warn(missing_docs)]

//
// Layers, each using only the ones before it (`tests/layers.rs` enforces it):
// algorithm (error, path, time_scaler, speed_aware, tracking, nearest, metric, whole) → models (robot) →
// controllers (controller) → reference sources (source) → simulation (sim) → presets.

// Algorithm.
mod error;
mod governor;
mod metric;
mod nearest;
pub mod path;
mod rate_profile;
mod speed_aware;
mod time_scaler;
mod tracking;
pub mod whole;
// Models.
pub mod robot;
// Controllers.
pub mod controller;
// Reference sources.
pub mod source;
// Simulation.
pub mod sim;
// Presets.
pub mod presets;

pub use error::{compact_numbers, Error, Result, Status};
pub use governor::{GovernorState, Hold, Progress, RateLimits, SpeedCaps, SpeedFactorUnit, StopReport};
pub use metric::{distance, ErrorMetric, FnMap, JointSpace, Remembered, TaskMap};
pub use nearest::{NearestConfig, NearestGrid, MAX_GRID_VALUES};
pub use path::{Boundary, Path, PiecewisePath};
pub use rate_profile::{RateProfile, RateState};
pub use speed_aware::{PathSpeed, SpeedAware, SpeedAwareState, SpeedEstimate};
pub use time_scaler::{
    Governed, Measurement, Mode, Policy, RateMode, ScalerConfig, ScalerState, Tick, TimeScaler, CHECK_SLACK,
};
pub use tracking::{Reference, TrackingScaler};

pub use robot::{forward_dynamics, inverse_dynamics, ArmCom, Dynamics, PositioningTool};
pub use robot::{
    FrameId, FramePoint, JointDynamics, JointKind, Multibody, PlantEffects, PlantEffectsConfig, UrdfOptions,
};

pub use controller::{ComputedTorque, Controller, IndependentPid, PdConfig, PdGravity, PidConfig};

pub use source::{
    hollerbach_rate, retime_uniform, ErrorScaling, FixedTiming, ReferenceSource, SourceSample, TorqueLimited,
    TorqueLimitedConfig,
};

pub use sim::{simulate, Faults, Integrator, PayloadChange, Plant, SimConfig, Substeps, Summary, Trace};

pub use presets::{paper_controller_config, PaperTask};
