//! trajscale scenarios: one TOML schema (`[robot]`, `[path]`, `[controller]`, `[plant]`, `[error]`,
//! `[scaler]`, `[torque_limited]`, `[sim]`, `[[runs]]`, `[unknowns]`) parsed once, with every error naming the
//! file and the key path; the robots, paths and runs built from it and simulated.
//!
//! Unlike the core, this crate reads files: the scenario, the URDF and CSV files it names
//! (relative to the scenario's folder).

// `!(x > y)` is also true for NaN: the range checks rely on it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Units are written in brackets (`[s]`, `[kg]`), which rustdoc would read as links.
#![allow(rustdoc::broken_intra_doc_links)]

mod build;
mod csv;
mod error;
mod load;
mod pose_csv;
mod run;
mod schema;
mod unknowns;

pub use build::{shipped_robots, unit_label, Robot};
pub use csv::read_csv_path;
pub use error::{Error, Result};
pub use load::{Run, Scenario, TimingKind, TIMINGS};
pub use run::{simulate_many, Metrics, Prepared, MAX_TICKS};
pub use schema::*;
pub use toml::Value;
pub use unknowns::Unknowns;

/// The keys of `[scaler]` (an override may name them without the `scaler.` prefix).
pub const SCALER_KEYS: &[&str] = &[
    "policy",
    "t_check",
    "e1",
    "e2",
    "speedup",
    "slowdown",
    "e_ok",
    "min_factor",
    "max_factor",
    "target",
    "speed_error",
    "memory",
    "mode",
    "initial_check",
    "min_rate",
    "max_rate",
    "rate_slew",
];
