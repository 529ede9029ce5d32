//! From settings to the objects of a simulation: the robot (nominal model, plant, tool), the
//! joint path and its start, and the error metric. Errors name the key path.

use std::f64::consts::PI;
use std::path::PathBuf;

use trajscale::{
    ArmCom, Boundary, Dynamics, ErrorMetric, JointSpace, PaperTask, Path, PiecewisePath, PositioningTool, TaskMap,
};

use crate::error::{core, KeyError, KeyResult};
use crate::schema::{PathSpec, PlantSpec, RobotSpec, Settings};

/// A robot the scenario can name, and what it offers.
#[derive(Debug, Clone)]
pub struct Robot {
    /// Its name.
    pub name: String,
    /// Number of joints.
    pub dof: usize,
    /// Nominal actuator limits [N·m or N] (len = dof).
    pub limits: Vec<f64>,
    /// Which joints are revolute (the others prismatic).
    pub revolute: Vec<bool>,
    /// The frame its tool point is in.
    pub tool_frame: String,
    model: Model,
}

#[derive(Debug, Clone)]
enum Model {
    /// The paper's positioning tool; its tool point is the arm's centre of mass.
    Paper,
}

/// The robots shipped with trajscale, by name.
pub fn shipped_robots() -> Vec<Robot> {
    vec![Robot {
        name: "positioning_tool".into(),
        dof: 2,
        limits: trajscale::robot::constants::TAU_MAX.to_vec(),
        revolute: vec![false, true],
        tool_frame: "arm_com".into(),
        model: Model::Paper,
    }]
}

/// The robot of `[robot]`.
pub(crate) fn robot(spec: &RobotSpec, _resolve: &dyn Fn(&str) -> PathBuf) -> KeyResult<Robot> {
    if spec.urdf.is_some() {
        return Err(KeyError::new("robot.urdf", "URDF robots are not available in this build"));
    }
    let name = spec.name.as_deref().unwrap_or_default();
    let robots = shipped_robots();
    let Some(robot) = robots.into_iter().find(|r| r.name == name) else {
        let names: Vec<String> = shipped_robots().into_iter().map(|r| r.name).collect();
        return Err(KeyError::new(
            "robot.name",
            format!("{name:?} is not a shipped robot (have: {})", names.join(", ")),
        ));
    };
    match robot.model {
        Model::Paper => {
            if spec.tool_frame.as_deref().is_some_and(|f| f != robot.tool_frame) {
                return Err(KeyError::new(
                    "robot.tool_frame",
                    "the positioning tool's tool point is its arm's centre of mass (arm_com)",
                ));
            }
            if spec.tool_offset.is_some() {
                return Err(KeyError::new("robot.tool_offset", "the positioning tool's tool point has no offset"));
            }
        }
    }
    Ok(robot)
}

impl Robot {
    /// The controller's model: the robot as described.
    pub(crate) fn nominal(&self) -> Box<dyn Dynamics> {
        match self.model {
            Model::Paper => Box::new(PositioningTool::nominal()),
        }
    }

    /// The real robot: the nominal one with a payload of `mass` [kg] and the plant's friction and armature.
    pub(crate) fn plant(&self, spec: &PlantSpec, mass: f64) -> KeyResult<Box<dyn Dynamics>> {
        let viscous = per_joint("plant.friction.viscous", spec.friction.viscous.as_deref(), self.dof)?;
        per_joint("plant.friction.coulomb", spec.friction.coulomb.as_deref(), self.dof)?;
        per_joint("plant.armature", spec.armature.as_deref(), self.dof)?;
        match self.model {
            Model::Paper => {
                if spec.friction.coulomb.as_ref().is_some_and(|c| c.iter().any(|v| *v != 0.0)) {
                    return Err(KeyError::new(
                        "plant.friction.coulomb",
                        "the positioning tool's model has viscous friction only",
                    ));
                }
                if spec.armature.as_ref().is_some_and(|a| a.iter().any(|v| *v != 0.0)) {
                    return Err(KeyError::new("plant.armature", "the positioning tool's model has no armature"));
                }
                let model = PositioningTool::nominal()
                    .with_payload(mass)
                    .map_err(|e| core("plant.payload.mass", e))?
                    .with_friction([viscous[0], viscous[1]])
                    .map_err(|e| core("plant.friction.viscous", e))?;
                Ok(Box::new(model))
            }
        }
    }

    /// The map from joints to the tool point.
    pub(crate) fn tool(&self) -> Box<dyn TaskMap + Send + Sync> {
        match self.model {
            Model::Paper => Box::new(ArmCom),
        }
    }
}

/// A per-joint vector of the plant (zeros when absent), its length checked.
fn per_joint(key: &str, values: Option<&[f64]>, dof: usize) -> KeyResult<Vec<f64>> {
    match values {
        None => Ok(vec![0.0; dof]),
        Some(v) if v.len() == dof => Ok(v.to_vec()),
        Some(v) => Err(KeyError::new(key, format!("has {} values for a robot of {dof} joints", v.len()))),
    }
}

/// A joint path, where the robot starts, and the error scale the path suggests.
#[derive(Debug, Clone)]
pub(crate) struct BuiltPath {
    pub path: PiecewisePath,
    pub start: Vec<f64>,
    /// The length [m] an error in percent is relative to by default (a circle's radius).
    pub scale: Option<f64>,
}

/// The joint path of `[path]` for `robot`.
pub(crate) fn path(spec: &PathSpec, robot: &Robot, resolve: &dyn Fn(&str) -> PathBuf) -> KeyResult<BuiltPath> {
    if let Some(c) = &spec.paper_circle {
        if !matches!(robot.model, Model::Paper) {
            return Err(KeyError::new(
                "path.paper_circle",
                "is the positioning tool's task; use robot.name = \"positioning_tool\"",
            ));
        }
        let task = PaperTask { centre: c.centre, radius: c.radius, duration: c.duration, ..PaperTask::paper() };
        let path = task.joint_path(c.samples).map_err(|e| core("path.paper_circle", e))?;
        let start = if c.start_on_path {
            task.joint_reference(0.0).map(|j| j.q.to_vec())
        } else {
            task.start_joint_positions().map(|q| q.to_vec())
        }
        .map_err(|e| core("path.paper_circle", e))?;
        return Ok(BuiltPath { path, start, scale: Some(c.radius) });
    }
    let path = if let Some(w) = &spec.waypoints {
        if w.points[0].len() != robot.dof {
            return Err(KeyError::new(
                "path.waypoints.points[0]",
                format!("has {} joints, the robot {}", w.points[0].len(), robot.dof),
            ));
        }
        let boundary = if w.boundary == "natural" { Boundary::Natural } else { Boundary::Clamped };
        let points: Vec<f64> = w.points.concat();
        PiecewisePath::spline(&w.times, &points, robot.dof, boundary).map_err(|e| core("path.waypoints", e))?
    } else if let Some(c) = &spec.csv {
        let file = resolve(&c.file);
        crate::csv::read_csv_path(&file, robot.dof).map_err(|(row, message)| {
            let place = if row == 0 { String::new() } else { format!(" row {row}") };
            KeyError::new("path.csv.file", format!("{}{place}: {message}", file.display()))
        })?
    } else {
        return Err(KeyError::new("path.cartesian", "Cartesian paths are not available in this build"));
    };
    let n = robot.dof;
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    path.eval(0.0, &mut q, &mut dq, &mut ddq);
    Ok(BuiltPath { path, start: q, scale: None })
}

/// The error metric of `[error]`: the tool point or the joints, in % of a scale, mm or degrees.
pub(crate) fn metric(
    settings: &Settings,
    robot: &Robot,
    path: &BuiltPath,
) -> KeyResult<ErrorMetric<Box<dyn TaskMap + Send + Sync>>> {
    let e = &settings.error;
    let map: Box<dyn TaskMap + Send + Sync> =
        if e.space == "joint" { Box::new(JointSpace { dof: robot.dof }) } else { robot.tool() };
    let scale = match e.unit.as_str() {
        // e = 100·d/scale: d in m gives mm with scale 0.1 m, d in rad gives degrees with 100·π/180.
        "mm" => 0.1,
        "deg" => 100.0 * PI / 180.0,
        _ => match (e.scale, path.scale, e.space.as_str()) {
            (Some(s), _, _) => s,
            (None, Some(s), "tool") => s,
            _ => {
                return Err(KeyError::new(
                    "error.scale",
                    "is needed for unit = \"percent\" (the length [m] or angle [rad] the error is a percentage of)",
                ))
            }
        },
    };
    ErrorMetric::new(map, scale).map_err(|err| core("error.scale", err))
}

/// The name of the error's unit, for tables and plots.
pub fn unit_label(settings: &Settings) -> &'static str {
    match settings.error.unit.as_str() {
        "mm" => "mm",
        "deg" => "deg",
        _ => "%",
    }
}
