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
mod counts;
mod csv;
mod diverged;
mod error;
mod files;
mod limits;
mod load;
mod metrics;
mod pose_csv;
mod run;
mod schema;
mod unknowns;

pub use build::{shipped_robots, unit_label, Robot};
pub use counts::MAX_SUBSTEPS;
pub use csv::{parse_csv_path, read_csv_path};
pub use error::{Error, Result};
pub use files::{read_text, MAX_CSV_BYTES, MAX_SCENARIO_BYTES, MAX_URDF_BYTES};
pub use load::{Run, Scenario, Timing, TIMINGS};
pub use metrics::METRICS;
pub use pose_csv::parse_pose_csv;
pub use run::{simulate_many, Metrics, Prepared, MAX_TICKS};
pub use schema::*;
pub use toml::Value;
pub use unknowns::Unknowns;

/// The keys of `[scaler]` by short name (an override may use it instead of the key path), each
/// with its key path: read from the core's `ScalerConfig` (its default and every policy kind's
/// parameters), so a field added there is a key here. `policy` is `scaler.policy.kind`.
pub fn scaler_keys() -> Vec<(String, String)> {
    let mut paths = Vec::new();
    let mut add = |value: serde_json::Value, prefix: &str| {
        if let serde_json::Value::Object(table) = value {
            for (key, value) in table {
                let path = format!("{prefix}{key}");
                match value {
                    serde_json::Value::Object(_) => (),
                    _ if paths.iter().any(|(_, p)| *p == path) => (),
                    _ => paths.push((if key == "kind" { "policy".to_string() } else { key }, path)),
                }
            }
        }
    };
    let defaults = serde_json::to_value(trajscale::ScalerConfig::default()).unwrap_or_default();
    add(defaults.clone(), "scaler.");
    for policy in trajscale::Policy::every_kind() {
        add(serde_json::to_value(policy).unwrap_or_default(), "scaler.policy.");
    }
    add(defaults.get("nearest").cloned().unwrap_or_default(), "scaler.nearest.");
    paths
}

/// The key path of a short `[scaler]` key (`e1` → `scaler.policy.e1`), if it is one.
pub fn scaler_key(short: &str) -> Option<String> {
    scaler_keys().into_iter().find(|(k, _)| k == short).map(|(_, path)| path)
}

/// A key of `[scaler]` by its short name (`t_check`) as its full path (`scaler.t_check`); any other
/// key as it is.
pub(crate) fn full_key(key: &str) -> String {
    let short = if key.contains('.') { None } else { crate::scaler_key(key) };
    short.unwrap_or_else(|| key.to_string())
}

/// PD + gravity's gains on acceleration [1/s², 1/s] for the double pole at `−omega` [rad/s]:
/// `K_p = ω²`, `K_d = 2ω`.
pub(crate) fn pd_double_pole(omega: f64) -> (f64, f64) {
    (omega * omega, 2.0 * omega)
}

/// `table` read as `T` by serde (the scenario's reading: unknown and mistyped keys named), or the
/// key path and message of the first error.
pub fn from_table<T: serde::de::DeserializeOwned>(table: &toml::Table) -> std::result::Result<T, (String, String)> {
    load::deserialize(table).map_err(|e| (e.key, e.message))
}
