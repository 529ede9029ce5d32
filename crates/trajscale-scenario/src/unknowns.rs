//! `[unknowns]`: the grid of what the controller does not know about the robot, over which
//! `trajscale compare` (and `tune --robust`) runs every method: a scenario-wide table.

use serde::{Deserialize, Serialize};

use crate::error::{KeyError, KeyResult};
use crate::schema::{at_least, positive};

/// `[unknowns]`: each list is the values of one unknown; an empty (or missing) list leaves the
/// scenario's own value.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Unknowns {
    /// Payloads [kg] (`plant.payload.mass`, ≥ 0).
    pub payload: Vec<f64>,
    /// Viscous friction of every revolute joint [N·m·s/rad] (≥ 0).
    pub friction: Vec<f64>,
    /// Real torque limits / nominal (`plant.limit_scale`, > 0).
    pub limit_scale: Vec<f64>,
}

impl Unknowns {
    /// The unknowns' names with their values, in grid order (payload, friction, limit_scale).
    pub fn lists(&self) -> [(&'static str, &[f64]); 3] {
        [("payload", &self.payload), ("friction", &self.friction), ("limit_scale", &self.limit_scale)]
    }

    /// Checks every value; the key path names the list and the index.
    pub(crate) fn validate(&self) -> KeyResult<()> {
        for (name, values) in self.lists() {
            for (i, v) in values.iter().enumerate() {
                let key = format!("{name}[{i}]");
                match name {
                    "limit_scale" => positive(&key, *v)?,
                    _ => at_least(&key, *v, 0.0)?,
                }
            }
            if let Some(i) = (1..values.len()).find(|&i| values[..i].contains(&values[i])) {
                return Err(KeyError::new(format!("{name}[{i}]"), format!("repeats the value {}", values[i])));
            }
        }
        Ok(())
    }
}
