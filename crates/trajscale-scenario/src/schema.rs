//! The scenario schema: the settings of one run, every table with its defaults and range checks
//! naming the key path. Read by serde with `deny_unknown_fields`; written back (resolved) into
//! `summary.json`.

use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize};

use crate::counts::{count, whole, whole_opt, whole_u64, MAX_CARTESIAN_SAMPLES, MAX_PATH_SAMPLES, MAX_SUBSTEPS};
use crate::error::{KeyError, KeyResult};
use trajscale::robot::{MAX_INERTIA, MAX_LENGTH, MAX_MASS, MAX_STATE};

/// Everything that defines one run besides its name and timing (the scenario's tables, merged
/// with the run's own).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// The robot: a shipped one or a URDF file, and its tool.
    pub robot: RobotSpec,
    /// The path to follow.
    pub path: PathSpec,
    /// The controller (nominal model, gains, limits).
    #[serde(default)]
    pub controller: ControllerSpec,
    /// The real robot: what the controller does not know.
    #[serde(default)]
    pub plant: PlantSpec,
    /// Where and in which unit the tracking error is measured.
    #[serde(default)]
    pub error: ErrorSpec,
    /// The error-based scaler: the core's configuration itself (its duration is the path's).
    #[serde(default)]
    pub scaler: trajscale::ScalerConfig,
    /// The torque-limited on-line baseline.
    #[serde(default)]
    pub torque_limited: TorqueLimitedSpec,
    /// Control period, integration and length of the simulation.
    #[serde(default)]
    pub sim: SimSpec,
}

/// `[robot]`: exactly one of `name` (a shipped robot) and `urdf` (a file, relative to the scenario).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// A shipped robot (`positioning_tool`, or one of `trajscale robots`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A URDF file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// The frame of the tool (default: the robot's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool_frame: Option<String>,
    /// The tool point in the tool frame [m] (len = 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool_offset: Option<[f64; 3]>,
    /// The link the moving chain starts from (default: the URDF's root); joints above are rigid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// The link the moving chain ends at (default: every joint below `base` moves); also the
    /// default tool frame of a URDF file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<String>,
    /// Joints held rigid, `{ joint = position }` [rad or m]; joints off the chain are rigid at 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locked: Option<BTreeMap<String, f64>>,
}

/// `[path]`: exactly one of its sub-tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// The paper's circle task (the positioning tool only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_circle: Option<PaperCircleSpec>,
    /// A joint-space cubic spline through timed waypoints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<WaypointsSpec>,
    /// A sampled joint trajectory read from a CSV file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<CsvSpec>,
    /// A Cartesian path of the tool, turned into a joint path by inverse kinematics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cartesian: Option<CartesianSpec>,
    /// Run a path (or `sim.start`) beyond the URDF's joint position limits instead of refusing it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_beyond_limits: bool,
}

/// `[path.paper_circle]`: the paper's task (docs/positioning-tool.md), its defaults the spec's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PaperCircleSpec {
    /// Samples of the joint path (2 ..= 10⁷).
    #[serde(deserialize_with = "whole")]
    pub samples: usize,
    /// Circle centre [m].
    pub centre: [f64; 2],
    /// Circle radius [m].
    pub radius: f64,
    /// Original travel time [s].
    pub duration: f64,
    /// Start at the path's first point instead of the task's offset start.
    pub start_on_path: bool,
}

impl Default for PaperCircleSpec {
    fn default() -> Self {
        let task = trajscale::PaperTask::paper();
        Self { samples: 401, centre: task.centre, radius: task.radius, duration: task.duration, start_on_path: false }
    }
}

/// `[path.waypoints]`: joint positions at times, joined by a C² cubic spline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// Times [s], strictly increasing.
    pub times: Vec<f64>,
    /// Joint positions per time (each len = dof) [rad or m].
    pub points: Vec<Vec<f64>>,
    /// End conditions: `clamped` (rest to rest) or `natural`.
    #[serde(default = "clamped")]
    pub boundary: String,
}

fn clamped() -> String {
    "clamped".into()
}

/// `[path.csv]`: rows `t, q1..qn[, dq1..dqn[, ddq1..ddqn]]` (a header line is allowed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvSpec {
    /// The file, relative to the scenario.
    pub file: String,
}

/// `[path.cartesian]`: a polyline through points, a circle, or poses read from a CSV file, of the
/// tool; with or without the tool frame's orientation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartesianSpec {
    /// Original travel time [s] (a rest-to-rest minimum-jerk timing along the whole path; a
    /// file's own times are scaled to it).
    pub duration: f64,
    /// Joint positions to start the inverse kinematics from (len = dof; default: the robot's home).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<Vec<f64>>,
    /// Samples of the Cartesian path: of the circle (default 401), or of each segment of the
    /// polyline (default 100); inverse kinematics at each, a C² spline between them.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "whole_opt")]
    pub samples: Option<usize>,
    /// Points of a polyline [m] (each len = 3), in the robot's base frame; the tool rests at each.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 3]>>,
    /// A circle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub circle: Option<CircleSpec>,
    /// A CSV file of poses, rows `t, x, y, z, qx, qy, qz, qw` [s, m, quaternion] (a header line
    /// is allowed), relative to the scenario; inverse kinematics at each row.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The tool frame's orientation: `free` (the position alone; the default without
    /// `quaternion`, `rpy` or `quaternions`), `seed` (the seed's, held), `fixed` (`quaternion` or
    /// `rpy`, held) or `turning` (a circle's: from `quaternion`, `rpy` or the seed's, turned
    /// about the normal with the circle). `quaternions` give one per polyline point (slerp
    /// between them on the position's timing law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<String>,
    /// An orientation as a quaternion `[x, y, z, w]` in the base frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion: Option<[f64; 4]>,
    /// An orientation as fixed-axis roll, pitch, yaw [rad] (URDF's `Rz·Ry·Rx`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[f64; 3]>,
    /// One quaternion `[x, y, z, w]` per polyline point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternions: Option<Vec<[f64; 4]>>,
}

/// How `[path.cartesian]` prescribes the tool frame's orientation (resolved from its keys).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OrientationLaw {
    /// Position only.
    Free,
    /// Held at the seed's orientation.
    Seed,
    /// Held at the given quaternion `[x, y, z, w]`.
    Fixed([f64; 4]),
    /// Turning with a circle from the given start (`None`: the seed's).
    Turning(Option<[f64; 4]>),
    /// One per polyline point (`quaternions`), or per row of the file.
    PerPoint,
}

impl CartesianSpec {
    /// The orientation law its keys give (validated).
    pub fn orientation_law(&self) -> OrientationLaw {
        let given = self.quaternion.or_else(|| self.rpy.map(quaternion_of_rpy));
        match self.orientation.as_deref() {
            Some("seed") => OrientationLaw::Seed,
            Some("turning") => OrientationLaw::Turning(given),
            Some("fixed") => OrientationLaw::Fixed(given.unwrap_or([0.0, 0.0, 0.0, 1.0])),
            Some(_) => OrientationLaw::Free,
            None if self.quaternions.is_some() || self.file.is_some() => OrientationLaw::PerPoint,
            None => given.map_or(OrientationLaw::Free, OrientationLaw::Fixed),
        }
    }
}

/// The quaternion `[x, y, z, w]` of fixed-axis roll, pitch, yaw [rad].
fn quaternion_of_rpy(rpy: [f64; 3]) -> [f64; 4] {
    use trajscale::robot::multibody::{quaternion_from_rotation, rotation_from_rpy};
    quaternion_from_rotation(&rotation_from_rpy(rpy))
}

/// `[path.cartesian.circle]`: one revolution, starting on the base's x axis projected into its
/// plane (the y axis if the normal is along x).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Centre [m] in the base frame.
    pub centre: [f64; 3],
    /// Radius [m].
    pub radius: f64,
    /// Normal of the circle's plane (counter-clockwise about it).
    #[serde(default = "z_axis")]
    pub normal: [f64; 3],
}

fn z_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// `[controller]`: the feedback law and its gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    /// `computed_torque` (the paper's PID on the nominal model), `pd_gravity` (PD plus the
    /// nominal gravity) or `independent_pid` (per-joint PID, no model).
    pub kind: String,
    /// Pole [rad/s]: computed torque `K_d = 3ω`, `K_p = 3ω²`, `K_i = ω³`; the model-free laws
    /// the same gains times each joint's inertia at the start (PD + gravity: `2ω`, `ω²`).
    pub omega: f64,
    /// Bound on each integral of the error [rad·s or m·s].
    pub integral_limit: f64,
    /// The nominal torque limits [N·m or N] (len = dof; default: the robot's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_limits: Option<Vec<f64>>,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        Self {
            kind: "computed_torque".into(),
            omega: 10.0,
            integral_limit: trajscale::controller::DEFAULT_INTEGRAL_LIMIT,
            torque_limits: None,
        }
    }
}

/// `[plant]`: the real robot differs from the controller's model by these.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSpec {
    /// A payload at the tool.
    pub payload: PayloadSpec,
    /// Joint friction: a table, or `"urdf"` (the URDF's `<dynamics damping friction>`; a
    /// `viscous` or `coulomb` given over it replaces that part).
    #[serde(deserialize_with = "friction_spec")]
    pub friction: FrictionSpec,
    /// Rotor inertia added to each joint's diagonal [kg·m² or kg] (len = dof).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub armature: Option<Vec<f64>>,
    /// Real torque limits as a fraction of the nominal ones (> 0).
    pub limit_scale: f64,
    /// Sensor noise and dropout.
    pub sensor: SensorSpec,
    /// The payload changes mid-motion.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub payload_change: Option<PayloadChangeSpec>,
}

impl Default for PlantSpec {
    fn default() -> Self {
        Self {
            payload: PayloadSpec::default(),
            friction: FrictionSpec::default(),
            armature: None,
            limit_scale: 1.0,
            sensor: SensorSpec::default(),
            payload_change: None,
        }
    }
}

/// `[plant.payload]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PayloadSpec {
    /// Mass [kg] (≥ 0), a point at the tool.
    pub mass: f64,
}

/// `[plant.friction]`: per joint (len = dof; default none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionSpec {
    /// Viscous coefficients [N·m·s/rad or N·s/m] (≥ 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscous: Option<Vec<f64>>,
    /// Coulomb friction [N·m or N] (≥ 0), smoothed as `f_c·tanh(q̇ / smoothing)`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coulomb: Option<Vec<f64>>,
    /// Velocity over which the Coulomb friction changes sign [rad/s or m/s] (> 0).
    pub smoothing: f64,
    /// Viscous and Coulomb friction from the URDF's `<dynamics damping friction>` (written
    /// `friction = "urdf"`, or `urdf = true` in the table); `viscous` or `coulomb` given as well
    /// (a run's, a sweep's) replace that part of the URDF's.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub urdf: bool,
}

impl Default for FrictionSpec {
    fn default() -> Self {
        Self {
            viscous: None,
            coulomb: None,
            smoothing: trajscale::robot::PlantEffectsConfig::default().smoothing,
            urdf: false,
        }
    }
}

/// `plant.friction`: a `[plant.friction]` table (its own messages kept) or the word `"urdf"`.
fn friction_spec<'de, D: Deserializer<'de>>(deserializer: D) -> Result<FrictionSpec, D::Error> {
    struct Friction;
    impl<'de> serde::de::Visitor<'de> for Friction {
        type Value = FrictionSpec;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a [plant.friction] table or \"urdf\"")
        }
        fn visit_str<E: serde::de::Error>(self, word: &str) -> Result<FrictionSpec, E> {
            match word {
                "urdf" => Ok(FrictionSpec { urdf: true, ..FrictionSpec::default() }),
                _ => Err(E::custom(format!("{word:?} is not a friction; give a table or \"urdf\""))),
            }
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<FrictionSpec, A::Error> {
            FrictionSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    deserializer.deserialize_any(Friction)
}

/// `[plant.sensor]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// Standard deviation of white noise on each measured joint position and velocity (≥ 0).
    pub noise_std: f64,
    /// Seed of the noise.
    #[serde(deserialize_with = "whole_u64")]
    pub seed: u64,
    /// Clock interval `[from, to)` [s] in which every reading fails.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dropout: Option<[f64; 2]>,
}

/// `[plant.payload_change]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadChangeSpec {
    /// Clock time of the change [s] (≥ 0).
    pub t: f64,
    /// Payload mass from then on [kg] (≥ 0).
    pub mass: f64,
}

/// `[error]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ErrorSpec {
    /// `tool` (the tool point, by forward kinematics), `pose` (the tool point and the tool
    /// frame's orientation) or `joint`.
    pub space: String,
    /// `percent` (of `scale`), `mm` (tool, pose) or `deg` (joint).
    pub unit: String,
    /// The length [m] or angle [rad] the error is a percentage of (default: the circle's radius).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// The pose error's weight of the orientation: 1° counts as `angle_scale` mm (> 0; needed
    /// for `space = "pose"`, only there).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_scale: Option<f64>,
    /// How the pose error combines its parts: `norm` (`√(Δp² + (L·θ)²)`, the default) or
    /// `larger` (two channels, `max(Δp, L·θ)`: the scaler acts on the larger).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub combine: Option<String>,
}

impl Default for ErrorSpec {
    fn default() -> Self {
        Self { space: "tool".into(), unit: "percent".into(), scale: None, angle_scale: None, combine: None }
    }
}

/// `[torque_limited]`: the on-line torque-limited baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TorqueLimitedSpec {
    /// Fraction of each limit kept for feedback, in `[0, 1)`.
    pub margin: f64,
    /// Gain [1/s] of the rate's return to 1.
    pub gain: f64,
}

impl Default for TorqueLimitedSpec {
    fn default() -> Self {
        Self { margin: 0.05, gain: trajscale::source::DEFAULT_GAIN }
    }
}

/// `[sim]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSpec {
    /// Control period [s].
    pub dt: f64,
    /// How the plant is integrated between two control samples: `"auto"` (the default:
    /// `"ros34pw2"` for a plant with joint friction, else `"rk4"`), `"rk4"` (classical RK4),
    /// `"ros34pw2"` (the Rosenbrock–W method ROS34PW2 with the joint damping implicit, 4 dynamics
    /// passes per step, its steps chosen by its error estimate), `"ros2"` (the Rosenbrock–W
    /// method ROS2: 2 passes per step, second order; fast at `substeps = 1`) or
    /// `"implicit_euler"` (semi-implicit Euler with the joint damping implicit: one dynamics pass
    /// per step, stable at any friction, first order).
    pub integrator: String,
    /// Integration steps per control period: `"auto"` (RK4: as many as the stiffest joint's
    /// damping over its inertia needs, 1 without stiff friction; Rosenbrock: per step, from its
    /// error estimate; implicit Euler: 1) or a number ≥ 1.
    pub substeps: SubstepsSpec,
    /// Time simulated after the motion's end [s].
    pub extra_time: f64,
    /// Hard end of the run [s] (default: the slowest motion the timing allows plus `extra_time`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_time: Option<f64>,
    /// Joint positions the robot starts from, at rest (len = dof; default: the path's start).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start: Option<Vec<f64>>,
}

impl Default for SimSpec {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            integrator: INTEGRATORS[0].0.into(),
            substeps: SubstepsSpec::Word("auto".into()),
            extra_time: 1.0,
            max_time: None,
            start: None,
        }
    }
}

/// Every `[sim] integrator`, as a scenario writes it.
pub const INTEGRATORS: [(&str, trajscale::sim::Integrator); 5] = [
    ("auto", trajscale::sim::Integrator::Auto),
    ("rk4", trajscale::sim::Integrator::Rk4),
    ("ros2", trajscale::sim::Integrator::Ros2),
    ("ros34pw2", trajscale::sim::Integrator::Ros34pw2),
    ("implicit_euler", trajscale::sim::Integrator::ImplicitEuler),
];

/// `[sim] substeps`: `"auto"` or a number of steps (an integer, or an integer-valued float as
/// grids give).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SubstepsSpec {
    /// This many steps per control period (1 ..= `MAX_SUBSTEPS`).
    Count(usize),
    /// `"auto"`.
    Word(String),
}

impl<'de> Deserialize<'de> for SubstepsSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(SubstepsVisitor)
    }
}

struct SubstepsVisitor;

impl serde::de::Visitor<'_> for SubstepsVisitor {
    type Value = SubstepsSpec;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("\"auto\" or a whole number >= 1")
    }

    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<SubstepsSpec, E> {
        match v {
            "auto" => Ok(SubstepsSpec::Word(v.into())),
            _ => Err(E::custom(format!("must be \"auto\" or a whole number >= 1, got {v:?}"))),
        }
    }

    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<SubstepsSpec, E> {
        usize::try_from(v).map(SubstepsSpec::Count).map_err(|_| E::custom(format!("{v} is too large")))
    }

    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<SubstepsSpec, E> {
        u64::try_from(v)
            .map_err(|_| E::custom(format!("must be \"auto\" or a whole number >= 1, got {v}")))
            .and_then(|v| self.visit_u64(v))
    }

    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<SubstepsSpec, E> {
        match trajscale::whole::of_f64(v) {
            Some(v) => self.visit_u64(v),
            None => Err(E::custom(format!("must be \"auto\" or a whole number >= 1, got {}", shown(v)))),
        }
    }
}

impl SimSpec {
    /// The core's integrator (the name checked by `validate`).
    pub fn integrator(&self) -> trajscale::sim::Integrator {
        INTEGRATORS.iter().find(|(name, _)| *name == self.integrator).map_or(Default::default(), |(_, i)| *i)
    }

    /// The core's substeps (checked by `validate`).
    pub fn substeps(&self) -> trajscale::sim::Substeps {
        match self.substeps {
            SubstepsSpec::Count(k) => trajscale::sim::Substeps::Fixed(k),
            SubstepsSpec::Word(_) => trajscale::sim::Substeps::Auto,
        }
    }
}

// ---- range checks ------------------------------------------------------------------------------

/// Largest magnitude of any number of a scenario: beyond every physical setting, far within
/// `f64`, so that products of settings stay finite.
pub const MAX_VALUE: f64 = 1e12;
/// Smallest control period [s].
pub const MIN_DT: f64 = 1e-6;

/// `v` for a message: plain when short, in exponent form when it would be long.
pub(crate) fn shown(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

fn finite(key: &str, v: f64) -> KeyResult<()> {
    bounded(key, v, MAX_VALUE)
}

/// Finite with `|v| ≤ max`.
fn bounded(key: &str, v: f64, max: f64) -> KeyResult<()> {
    if !v.is_finite() {
        Err(KeyError::new(key, format!("must be a finite number, got {v}")))
    } else if v.abs() > max {
        Err(KeyError::new(key, format!("must be within ±{}, got {}", shown(max), shown(v))))
    } else {
        Ok(())
    }
}

pub(crate) fn at_least(key: &str, v: f64, lo: f64) -> KeyResult<()> {
    finite(key, v)?;
    if v >= lo {
        Ok(())
    } else {
        Err(KeyError::new(key, format!("must be >= {lo}, got {}", shown(v))))
    }
}

pub(crate) fn positive(key: &str, v: f64) -> KeyResult<()> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(KeyError::new(key, format!("must be > 0, got {}", shown(v))))
    }
}

fn within(key: &str, v: f64, lo_open: f64, hi: f64) -> KeyResult<()> {
    finite(key, v)?;
    if v > lo_open && v <= hi {
        Ok(())
    } else {
        Err(KeyError::new(key, format!("must be in ({lo_open}, {hi}], got {}", shown(v))))
    }
}

fn all_at_least(key: &str, values: &[f64], lo: f64) -> KeyResult<()> {
    for (i, v) in values.iter().enumerate() {
        at_least(&format!("{key}[{i}]"), *v, lo)?;
    }
    Ok(())
}

pub(crate) fn choice(key: &str, v: &str, names: &[&str]) -> KeyResult<()> {
    if names.contains(&v) {
        Ok(())
    } else {
        Err(KeyError::new(key, format!("must be one of {}, got {v:?}", names.join(", "))))
    }
}

impl Settings {
    /// The files these settings name, as `(key path, file as written)`: what a run reads
    /// besides the scenario (a resumed sweep or study must see the same bytes).
    pub fn files(&self) -> Vec<(&'static str, &str)> {
        let cartesian = self.path.cartesian.as_ref().and_then(|c| c.file.as_deref());
        [
            ("robot.urdf", self.robot.urdf.as_deref()),
            ("path.csv.file", self.path.csv.as_ref().map(|c| c.file.as_str())),
            ("path.cartesian.file", cartesian),
        ]
        .into_iter()
        .filter_map(|(key, file)| Some((key, file?)))
        .collect()
    }

    /// Checks every value's range (checks that need the robot or the path come when they are built).
    pub(crate) fn validate(&self) -> KeyResult<()> {
        self.robot.validate().map_err(|e| e.under("robot"))?;
        self.path.validate().map_err(|e| e.under("path"))?;
        self.controller.validate().map_err(|e| e.under("controller"))?;
        self.plant.validate().map_err(|e| e.under("plant"))?;
        self.error.validate().map_err(|e| e.under("error"))?;
        validate_scaler(&self.scaler).map_err(|e| e.under("scaler"))?;
        self.torque_limited.validate().map_err(|e| e.under("torque_limited"))?;
        self.sim.validate().map_err(|e| e.under("sim"))
    }
}

impl RobotSpec {
    fn validate(&self) -> KeyResult<()> {
        match (&self.name, &self.urdf) {
            (Some(_), Some(_)) => return Err(KeyError::new("urdf", "give either name or urdf, not both")),
            (None, None) => return Err(KeyError::new("", "needs name (a shipped robot) or urdf (a file)")),
            (Some(name), None) if name.to_lowercase().ends_with(".urdf") => {
                return Err(KeyError::new("name", format!("names a shipped robot; a URDF file is urdf = {name:?}")))
            }
            _ => {}
        }
        if let Some(offset) = &self.tool_offset {
            for (i, v) in offset.iter().enumerate() {
                bounded(&format!("tool_offset[{i}]"), *v, MAX_LENGTH)?;
            }
        }
        for (joint, value) in self.locked.iter().flatten() {
            finite(&format!("locked.{joint}"), *value)?;
        }
        Ok(())
    }
}

impl PathSpec {
    fn validate(&self) -> KeyResult<()> {
        let given =
            [self.paper_circle.is_some(), self.waypoints.is_some(), self.csv.is_some(), self.cartesian.is_some()];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err(KeyError::new("", "needs exactly one of paper_circle, waypoints, csv, cartesian"));
        }
        if let Some(c) = &self.paper_circle {
            c.validate().map_err(|e| e.under("paper_circle"))?;
        }
        if let Some(w) = &self.waypoints {
            w.validate().map_err(|e| e.under("waypoints"))?;
        }
        if let Some(c) = &self.cartesian {
            c.validate().map_err(|e| e.under("cartesian"))?;
        }
        Ok(())
    }
}

impl PaperCircleSpec {
    fn validate(&self) -> KeyResult<()> {
        count("samples", self.samples, 2, MAX_PATH_SAMPLES)?;
        finite("centre[0]", self.centre[0])?;
        finite("centre[1]", self.centre[1])?;
        positive("radius", self.radius)?;
        at_least("duration", self.duration, MIN_DT)
    }
}

impl WaypointsSpec {
    fn validate(&self) -> KeyResult<()> {
        choice("boundary", &self.boundary, &["clamped", "natural"])?;
        if self.times.len() < 2 {
            return Err(KeyError::new("times", format!("needs at least 2 times, got {}", self.times.len())));
        }
        if self.points.len() != self.times.len() {
            return Err(KeyError::new(
                "points",
                format!("has {} points for {} times", self.points.len(), self.times.len()),
            ));
        }
        for (i, t) in self.times.iter().enumerate() {
            finite(&format!("times[{i}]"), *t)?;
            if i > 0 && !(*t > self.times[i - 1]) {
                return Err(KeyError::new(
                    format!("times[{i}]"),
                    format!("must be after the previous time {}, got {t}", self.times[i - 1]),
                ));
            }
        }
        for (i, p) in self.points.iter().enumerate() {
            if p.len() != self.points[0].len() {
                return Err(KeyError::new(
                    format!("points[{i}]"),
                    format!("has {} joints, points[0] has {}", p.len(), self.points[0].len()),
                ));
            }
            for (j, v) in p.iter().enumerate() {
                finite(&format!("points[{i}][{j}]"), *v)?;
            }
        }
        Ok(())
    }
}

impl CartesianSpec {
    fn validate(&self) -> KeyResult<()> {
        at_least("duration", self.duration, MIN_DT)?;
        let fewest = if self.circle.is_some() { 3 } else { 2 };
        if let Some(samples) = self.samples {
            count("samples", samples, fewest, MAX_CARTESIAN_SAMPLES)?;
        }
        match (&self.points, &self.circle, &self.file) {
            (None, None, None) => return Err(KeyError::new("", "needs points (a polyline), circle or file (poses)")),
            (Some(points), None, None) => {
                if points.len() < 2 {
                    return Err(KeyError::new("points", format!("needs at least 2 points, got {}", points.len())));
                }
                // Inverse kinematics runs at every sample of every segment.
                let total = (points.len() - 1).saturating_mul(self.samples.unwrap_or(100));
                if total > MAX_CARTESIAN_SAMPLES {
                    return Err(KeyError::new(
                        "samples",
                        format!(
                            "{total} samples over {} segments, at most {MAX_CARTESIAN_SAMPLES} in all",
                            points.len() - 1
                        ),
                    ));
                }
                for (i, p) in points.iter().enumerate() {
                    for (j, v) in p.iter().enumerate() {
                        finite(&format!("points[{i}][{j}]"), *v)?;
                    }
                }
            }
            (None, Some(circle), None) => {
                for (j, v) in circle.centre.iter().chain(&circle.normal).enumerate() {
                    finite(&format!("circle.{}[{}]", if j < 3 { "centre" } else { "normal" }, j % 3), *v)?;
                }
                if circle.normal.iter().all(|v| *v == 0.0) {
                    return Err(KeyError::new("circle.normal", "must not be zero"));
                }
                positive("circle.radius", circle.radius)?;
            }
            (None, None, Some(_)) => {}
            _ => return Err(KeyError::new("", "give only one of points, circle and file")),
        }
        if let Some(seed) = &self.seed {
            for (i, v) in seed.iter().enumerate() {
                finite(&format!("seed[{i}]"), *v)?;
            }
        }
        self.validate_orientation()
    }

    /// The orientation keys: one law, its quaternions non-zero and finite.
    fn validate_orientation(&self) -> KeyResult<()> {
        if let Some(q) = &self.quaternion {
            quaternion("quaternion", q)?;
        }
        if let Some(rpy) = &self.rpy {
            for (j, v) in rpy.iter().enumerate() {
                finite(&format!("rpy[{j}]"), *v)?;
            }
        }
        if self.quaternion.is_some() && self.rpy.is_some() {
            return Err(KeyError::new("rpy", "give either quaternion or rpy, not both"));
        }
        let given = self.quaternion.is_some() || self.rpy.is_some();
        if let Some(quaternions) = &self.quaternions {
            let Some(points) = &self.points else {
                return Err(KeyError::new("quaternions", "give one per point of a polyline (points)"));
            };
            if quaternions.len() != points.len() {
                return Err(KeyError::new(
                    "quaternions",
                    format!("has {} quaternions for {} points", quaternions.len(), points.len()),
                ));
            }
            for (i, q) in quaternions.iter().enumerate() {
                quaternion(&format!("quaternions[{i}]"), q)?;
            }
            if given {
                return Err(KeyError::new("quaternions", "give either quaternions (per point) or one orientation"));
            }
        }
        let per_point = self.quaternions.is_some() || self.file.is_some();
        let Some(law) = &self.orientation else {
            return Ok(());
        };
        choice("orientation", law, &["free", "seed", "fixed", "turning"])?;
        match law.as_str() {
            _ if per_point => Err(KeyError::new(
                "orientation",
                "is given per point (quaternions, or the file's columns); leave orientation out",
            )),
            "free" | "seed" if given => Err(KeyError::new(
                "orientation",
                format!("{law:?} takes no quaternion or rpy (use orientation = \"fixed\")"),
            )),
            "fixed" if !given => Err(KeyError::new("orientation", "\"fixed\" needs quaternion or rpy")),
            "turning" if self.circle.is_none() => Err(KeyError::new("orientation", "\"turning\" is for a circle")),
            _ => Ok(()),
        }
    }
}

/// A quaternion `[x, y, z, w]`: finite, not zero.
fn quaternion(key: &str, q: &[f64; 4]) -> KeyResult<()> {
    for (j, v) in q.iter().enumerate() {
        finite(&format!("{key}[{j}]"), *v)?;
    }
    if q.iter().map(|v| v * v).sum::<f64>() < 1e-18 {
        return Err(KeyError::new(key, "a quaternion [x, y, z, w] must not be zero"));
    }
    Ok(())
}

impl ControllerSpec {
    fn validate(&self) -> KeyResult<()> {
        choice("kind", &self.kind, &["computed_torque", "pd_gravity", "independent_pid"])?;
        positive("omega", self.omega)?;
        at_least("integral_limit", self.integral_limit, 0.0)?;
        if let Some(limits) = &self.torque_limits {
            for (i, v) in limits.iter().enumerate() {
                positive(&format!("torque_limits[{i}]"), *v)?;
            }
        }
        Ok(())
    }
}

impl PlantSpec {
    fn validate(&self) -> KeyResult<()> {
        at_least("payload.mass", self.payload.mass, 0.0)?;
        bounded("payload.mass", self.payload.mass, MAX_MASS)?;
        if let Some(v) = &self.friction.viscous {
            all_at_least("friction.viscous", v, 0.0)?;
        }
        if let Some(c) = &self.friction.coulomb {
            all_at_least("friction.coulomb", c, 0.0)?;
        }
        positive("friction.smoothing", self.friction.smoothing)?;
        if let Some(a) = &self.armature {
            all_at_least("armature", a, 0.0)?;
            for (i, v) in a.iter().enumerate() {
                bounded(&format!("armature[{i}]"), *v, MAX_INERTIA)?;
            }
        }
        positive("limit_scale", self.limit_scale)?;
        at_least("sensor.noise_std", self.sensor.noise_std, 0.0)?;
        bounded("sensor.noise_std", self.sensor.noise_std, MAX_STATE)?;
        if let Some([from, to]) = self.sensor.dropout {
            at_least("sensor.dropout[0]", from, 0.0)?;
            finite("sensor.dropout[1]", to)?;
            if !(to > from) {
                let (from, to) = (shown(from), shown(to));
                return Err(KeyError::new("sensor.dropout[1]", format!("must be after dropout[0] = {from}, got {to}")));
            }
        }
        if let Some(change) = &self.payload_change {
            at_least("payload_change.t", change.t, 0.0)?;
            at_least("payload_change.mass", change.mass, 0.0)?;
            bounded("payload_change.mass", change.mass, MAX_MASS)?;
        }
        Ok(())
    }
}

impl ErrorSpec {
    fn validate(&self) -> KeyResult<()> {
        choice("space", &self.space, &["tool", "pose", "joint"])?;
        choice("unit", &self.unit, &["percent", "mm", "deg"])?;
        match (self.space.as_str(), self.unit.as_str()) {
            ("joint", "mm") => return Err(KeyError::new("unit", "mm is a unit of the tool's error, not the joints'")),
            ("tool" | "pose", "deg") => {
                return Err(KeyError::new("unit", "deg is a unit of the joints' error, not the tool's"))
            }
            _ => {}
        }
        if let Some(scale) = self.scale {
            if self.unit != "percent" {
                return Err(KeyError::new("scale", format!("is only for unit = \"percent\", not {:?}", self.unit)));
            }
            positive("scale", scale)?;
        }
        match (self.space.as_str(), self.angle_scale) {
            ("pose", None) => {
                return Err(KeyError::new("angle_scale", "is needed for space = \"pose\": the mm that 1° counts as"))
            }
            ("pose", Some(a)) => positive("angle_scale", a)?,
            (_, Some(_)) => return Err(KeyError::new("angle_scale", "is only for space = \"pose\"")),
            _ => {}
        }
        if let Some(combine) = &self.combine {
            if self.space != "pose" {
                return Err(KeyError::new("combine", "is only for space = \"pose\""));
            }
            choice("combine", combine, &["norm", "larger"])?;
        }
        Ok(())
    }
}

/// `table` with `scaler.policy.kind` filled in (the core's default kind) where a policy table
/// gives only parameters.
pub(crate) fn with_policy_kind(table: &toml::Table) -> std::borrow::Cow<'_, toml::Table> {
    let policy = table.get("scaler").and_then(|s| s.get("policy")).and_then(|p| p.as_table());
    if policy.is_none_or(|p| p.contains_key("kind")) {
        return std::borrow::Cow::Borrowed(table);
    }
    let mut table = table.clone();
    if let Some(toml::Value::Table(p)) = table.get_mut("scaler").and_then(|s| s.get_mut("policy")) {
        p.insert("kind".into(), trajscale::Policy::default().kind().into());
    }
    std::borrow::Cow::Owned(table)
}

/// The checks of `[scaler]`: the core's own, each error at its key path.
pub(crate) fn validate_scaler(c: &trajscale::ScalerConfig) -> KeyResult<()> {
    c.policy.validate().map_err(|e| core_at("policy", e))?;
    c.nearest.validate().map_err(|e| core_at("nearest", e))?;
    c.validate().map_err(|e| core_at("", e))
}

/// A core error at the key of its field under `table` (`""`: the scaler's own).
fn core_at(table: &str, err: trajscale::Error) -> KeyError {
    let message = match &err {
        trajscale::Error::InvalidConfig { reason, .. } => reason.clone(),
        other => other.to_string(),
    };
    KeyError::new(err.field(), message).under(table)
}

impl TorqueLimitedSpec {
    fn validate(&self) -> KeyResult<()> {
        at_least("margin", self.margin, 0.0)?;
        if self.margin >= 1.0 {
            return Err(KeyError::new("margin", format!("must be < 1, got {}", self.margin)));
        }
        positive("gain", self.gain)
    }
}

impl SimSpec {
    fn validate(&self) -> KeyResult<()> {
        within("dt", self.dt, 0.0, 0.1)?;
        at_least("dt", self.dt, MIN_DT)?;
        let names: Vec<&str> = INTEGRATORS.iter().map(|(name, _)| *name).collect();
        choice("integrator", &self.integrator, &names)?;
        if let SubstepsSpec::Count(k) = self.substeps {
            count("substeps", k, 1, MAX_SUBSTEPS)?;
        }
        at_least("extra_time", self.extra_time, 0.0)?;
        if let Some(t) = self.max_time {
            positive("max_time", t)?;
        }
        if let Some(start) = &self.start {
            for (i, v) in start.iter().enumerate() {
                bounded(&format!("start[{i}]"), *v, MAX_STATE)?;
            }
        }
        Ok(())
    }
}
