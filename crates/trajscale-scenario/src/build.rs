//! From settings to the objects of a simulation: the robot (nominal model, plant, tool), the
//! joint path and its start, and the error metric. Errors name the key path.

use std::f64::consts::PI;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use trajscale::robot::multibody::{
    circle, circle_turning, length_per_radian, polyline, polyline_poses, pose_path, CartesianSamples, FramePoseMap,
    IkOptions, PoseCombine,
};
use trajscale::{
    ArmCom, Boundary, Dynamics, ErrorMetric, FrameId, FramePoint, JointKind, JointSpace, Multibody, PaperTask, Path,
    PiecewisePath, PlantEffects, PlantEffectsConfig, PositioningTool, TaskMap, UrdfOptions,
};

use crate::error::{core, KeyError, KeyResult};
use crate::files::{read_text, MAX_URDF_BYTES};
use crate::limits::PositionLimits;
use crate::schema::{CartesianSpec, OrientationLaw, PathSpec, PlantSpec, RobotSpec, Settings};

/// The shipped robots' table (name → URDF file and tool frame), shared with Python.
const SHIPPED: &str = include_str!("../robots/robots.toml");

/// The shipped URDF files, by file name.
const URDFS: &[(&str, &str)] = &[
    ("ur5.urdf", include_str!("../robots/ur5.urdf")),
    ("panda.urdf", include_str!("../robots/panda.urdf")),
    ("iiwa.urdf", include_str!("../robots/iiwa.urdf")),
];

/// A robot the scenario can name, and what it offers.
#[derive(Debug, Clone)]
pub struct Robot {
    /// Its name.
    pub name: String,
    /// Number of joints.
    pub dof: usize,
    /// Nominal actuator limits [N·m or N] (len = dof).
    pub torque_limits: Vec<f64>,
    /// Which joints are revolute (the others prismatic).
    pub revolute: Vec<bool>,
    /// The frame its tool point is in.
    pub tool_frame: String,
    /// What the URDF model accepted as given or chose by default, one line each.
    pub warnings: Vec<String>,
    model: Model,
}

#[derive(Debug, Clone)]
enum Model {
    /// The paper's positioning tool; its tool point is the arm's centre of mass.
    Paper,
    /// A URDF multibody with its tool point at `offset` [m] in `frame`.
    Urdf { model: Arc<Multibody>, frame: FrameId, offset: [f64; 3] },
}

/// The robots shipped with trajscale: the paper's positioning tool and the URDF robots of
/// `python/trajscale/data/robots/robots.toml`.
pub fn shipped_robots() -> Vec<Robot> {
    let none = |file: &str| PathBuf::from(file);
    shipped_names()
        .into_iter()
        .filter_map(|name| robot(&RobotSpec { name: Some(name), ..RobotSpec::default() }, &none).ok())
        .collect()
}

fn positioning_tool() -> Robot {
    Robot {
        name: "positioning_tool".into(),
        dof: 2,
        torque_limits: trajscale::robot::constants::TORQUE_LIMITS.to_vec(),
        revolute: vec![false, true],
        tool_frame: "arm_com".into(),
        warnings: Vec::new(),
        model: Model::Paper,
    }
}

fn shipped_table() -> toml::Table {
    SHIPPED.parse().unwrap_or_default()
}

fn shipped_names() -> Vec<String> {
    std::iter::once("positioning_tool".to_string()).chain(shipped_table().keys().cloned()).collect()
}

/// The robot of `[robot]`.
pub(crate) fn robot(spec: &RobotSpec, resolve: &dyn Fn(&str) -> PathBuf) -> KeyResult<Robot> {
    let (xml, default_frame, key) = match (&spec.name, &spec.urdf) {
        (Some(name), _) if name == "positioning_tool" => return paper_robot(spec),
        (Some(name), _) => {
            let table = shipped_table();
            let Some(entry) = table.get(name).and_then(|e| e.as_table()) else {
                let names = shipped_names().join(", ");
                return Err(KeyError::new("robot.name", format!("{name:?} is not a shipped robot (have: {names})")));
            };
            let file = entry.get("urdf").and_then(|v| v.as_str()).unwrap_or_default();
            let xml = URDFS.iter().find(|(f, _)| *f == file).map(|(_, x)| x.to_string());
            let xml =
                xml.ok_or_else(|| KeyError::new("robot.name", format!("{name:?}: its URDF {file} is not built in")))?;
            (xml, entry.get("tool_frame").and_then(|v| v.as_str()).map(str::to_string), "robot.name")
        }
        (None, Some(file)) => {
            let path = resolve(file);
            let xml = read_text(&path, MAX_URDF_BYTES, "URDF file")
                .map_err(|message| KeyError::new("robot.urdf", format!("{}: {message}", path.display())))?;
            (xml, None, "robot.urdf")
        }
        (None, None) => return Err(KeyError::new("robot", "needs name (a shipped robot) or urdf (a file)")),
    };
    let options = UrdfOptions {
        base: spec.base.clone(),
        tip: spec.tip.clone(),
        locked: spec.locked.clone().unwrap_or_default(),
        tool_frame: spec.tool_frame.clone().or(default_frame.filter(|_| spec.tip.is_none())),
    };
    let model = Multibody::from_urdf_str_with(&xml, &options).map_err(|e| {
        let option = e.field().strip_prefix("urdf.").filter(|f| ["base", "tip", "locked", "tool_frame"].contains(f));
        core(option.map_or(key.to_string(), |f| format!("robot.{f}")), e)
    })?;
    let frame = model.tool_frame();
    let frame_name = model.tool_frame_name().to_string();
    let dof = model.dof();
    let torque_limits: Vec<f64> = model.torque_limits().to_vec();
    let revolute = model.joint_kinds().iter().map(|k| *k == JointKind::Revolute).collect();
    Ok(Robot {
        name: spec.name.clone().unwrap_or_else(|| model.name().to_string()),
        dof,
        torque_limits,
        revolute,
        tool_frame: frame_name,
        warnings: model.warnings().iter().map(ToString::to_string).collect(),
        model: Model::Urdf { model: Arc::new(model), frame, offset: spec.tool_offset.unwrap_or_default() },
    })
}

fn paper_robot(spec: &RobotSpec) -> KeyResult<Robot> {
    let robot = positioning_tool();
    if spec.tool_frame.as_deref().is_some_and(|f| f != robot.tool_frame) {
        return Err(KeyError::new(
            "robot.tool_frame",
            "the positioning tool's tool point is its arm's centre of mass (arm_com)",
        ));
    }
    if spec.tool_offset.is_some() {
        return Err(KeyError::new("robot.tool_offset", "the positioning tool's tool point has no offset"));
    }
    for (key, given) in [
        ("robot.base", spec.base.is_some()),
        ("robot.tip", spec.tip.is_some()),
        ("robot.locked", spec.locked.is_some()),
    ] {
        if given {
            return Err(KeyError::new(key, "the positioning tool has no URDF chain to choose from"));
        }
    }
    Ok(robot)
}

impl Robot {
    /// The URDF's joint position limits [rad or m] (±∞ for continuous joints) and joint names;
    /// None for the positioning tool.
    pub(crate) fn position_limits(&self) -> Option<PositionLimits<'_>> {
        match &self.model {
            Model::Paper => None,
            Model::Urdf { model, .. } => {
                let (lower, upper) = model.position_limits();
                Some(PositionLimits { lower, upper, names: model.joint_names() })
            }
        }
    }

    /// The controller's model: the robot as described.
    pub(crate) fn nominal(&self) -> Box<dyn Dynamics> {
        match &self.model {
            Model::Paper => Box::new(PositioningTool::nominal()),
            Model::Urdf { model, .. } => Box::new(model.as_ref().clone()),
        }
    }

    /// The real robot: the nominal one with a payload of `mass` [kg] at the tool and the plant's
    /// friction and armature.
    pub(crate) fn plant(&self, spec: &PlantSpec, mass: f64) -> KeyResult<Box<dyn Dynamics>> {
        let (viscous, coulomb) = match (&self.model, spec.friction.urdf) {
            (Model::Urdf { model, .. }, true) => {
                // The URDF's `<dynamics>`, each part replaced where the settings give it.
                let dynamics = model.joint_dynamics();
                let damping = dynamics.iter().map(|d| d.damping).collect();
                let friction = dynamics.iter().map(|d| d.friction).collect();
                let part = |key, given: &Option<Vec<f64>>, urdf| match given {
                    Some(v) => per_joint(key, Some(v.as_slice()), self.dof),
                    None => Ok(urdf),
                };
                let viscous = part("plant.friction.viscous", &spec.friction.viscous, damping)?;
                (viscous, part("plant.friction.coulomb", &spec.friction.coulomb, friction)?)
            }
            (Model::Paper, true) => {
                return Err(KeyError::new("plant.friction", "\"urdf\" needs a URDF robot; give viscous and coulomb"))
            }
            _ => (
                per_joint("plant.friction.viscous", spec.friction.viscous.as_deref(), self.dof)?,
                per_joint("plant.friction.coulomb", spec.friction.coulomb.as_deref(), self.dof)?,
            ),
        };
        let armature = per_joint("plant.armature", spec.armature.as_deref(), self.dof)?;
        let extra = |viscous: Vec<f64>| PlantEffectsConfig {
            viscous,
            coulomb: coulomb.clone(),
            smoothing: spec.friction.smoothing,
            armature: armature.clone(),
        };
        let effects = |e: trajscale::Error| core("plant", e);
        match &self.model {
            Model::Paper => {
                // The tool's own viscous friction (the paper's model, bit for bit); the rest on top.
                let model = PositioningTool::nominal()
                    .with_payload(mass)
                    .map_err(|e| core("plant.payload.mass", e))?
                    .with_friction([viscous[0], viscous[1]])
                    .map_err(|e| core("plant.friction.viscous", e))?;
                if coulomb.iter().chain(&armature).all(|v| *v == 0.0) {
                    return Ok(Box::new(model));
                }
                Ok(Box::new(PlantEffects::new(model, &extra(vec![])).map_err(effects)?))
            }
            Model::Urdf { model, frame, offset } => {
                let loaded = model.with_payload(mass, *frame, *offset).map_err(|e| core("plant.payload.mass", e))?;
                Ok(Box::new(PlantEffects::new(loaded, &extra(viscous)).map_err(effects)?))
            }
        }
    }

    /// The map from joints to the tool point.
    pub(crate) fn tool(&self) -> Box<dyn TaskMap + Send + Sync> {
        match &self.model {
            Model::Paper => Box::new(ArmCom),
            Model::Urdf { model, offset, .. } => {
                // The frame was found when the robot was built.
                match FramePoint::new(model.clone(), &self.tool_frame, *offset) {
                    Ok(point) => Box::new(point),
                    Err(_) => Box::new(JointSpace { dof: self.dof }),
                }
            }
        }
    }
}

impl Robot {
    /// The map from joints to the tool's pose for a pose error: 1° counts as `angle_scale` mm,
    /// the parts combined by `combine` (`norm`, the default, or `larger`).
    pub(crate) fn pose_map(
        &self,
        angle_scale: f64,
        combine: Option<&str>,
    ) -> KeyResult<Box<dyn TaskMap + Send + Sync>> {
        let Model::Urdf { model, offset, .. } = &self.model else {
            return Err(KeyError::new("error.space", "\"pose\" needs a URDF robot (the tool frame's orientation)"));
        };
        let length = length_per_radian(angle_scale).map_err(|e| core("error.angle_scale", e))?;
        let combine = if combine == Some("larger") { PoseCombine::Larger } else { PoseCombine::Norm };
        let map = FramePoseMap::new(model.clone(), &self.tool_frame, *offset, length, combine)
            .map_err(|e| core("robot.tool_frame", e))?;
        Ok(Box::new(map))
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

/// The joint paths a scenario has solved by inverse kinematics, kept for its next runs: a run's
/// unknowns (payload, friction, torque limits) and its scaler do not change its nominal path, so
/// `compare`, `sweep` and `tune` solve it once per process. Keyed on everything the solution
/// depends on; the last [`SolvedPaths::KEPT`] are kept. A clone shares them.
#[derive(Debug, Clone, Default)]
pub(crate) struct SolvedPaths(Arc<Mutex<Vec<(IkProblem, PiecewisePath)>>>);

/// The inputs of [`pose_path`]: the robot (its kinematics and limits), the tool point, the
/// Cartesian samples, the seed and the settings.
#[derive(Debug, Clone, PartialEq)]
struct IkProblem {
    model: Arc<Multibody>,
    frame: FrameId,
    offset: [f64; 3],
    samples: CartesianSamples,
    seed: Vec<f64>,
    options: IkOptions,
}

impl SolvedPaths {
    /// Problems kept (a sweep over path settings solves a new one per value).
    const KEPT: usize = 8;

    /// The joint path of `problem`, solved now or earlier.
    fn solve(&self, problem: IkProblem) -> trajscale::Result<PiecewisePath> {
        let known = self.kept().iter().find(|(p, _)| *p == problem).map(|(_, path)| path.clone());
        if let Some(path) = known {
            return Ok(path);
        }
        let IkProblem { model, frame, offset, samples, seed, options } = &problem;
        let path = pose_path(model, *frame, *offset, samples, seed, options)?;
        let mut kept = self.kept();
        if kept.len() == Self::KEPT {
            kept.remove(0);
        }
        kept.push((problem, path.clone()));
        Ok(path)
    }

    fn kept(&self) -> MutexGuard<'_, Vec<(IkProblem, PiecewisePath)>> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The joint path of `[path]` for `robot` (a Cartesian path's inverse kinematics kept in `solved`).
pub(crate) fn path(
    spec: &PathSpec,
    robot: &Robot,
    resolve: &dyn Fn(&str) -> PathBuf,
    solved: &SolvedPaths,
) -> KeyResult<BuiltPath> {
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
    let mut scale = None;
    let path = if let Some(w) = &spec.waypoints {
        if w.points[0].len() != robot.dof {
            // The joints by name, so that the user sees which to hold (`locked`) or cut (`tip`).
            let names = match &robot.model {
                Model::Urdf { model, .. } => format!(
                    " ({}; hold one with robot.locked or end the chain with robot.tip)",
                    model.joint_names().join(", ")
                ),
                Model::Paper => String::new(),
            };
            return Err(KeyError::new(
                "path.waypoints.points[0]",
                format!("has {} joints, the robot {}{names}", w.points[0].len(), robot.dof),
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
    } else if let Some(c) = &spec.cartesian {
        let Model::Urdf { model, frame, offset } = &robot.model else {
            return Err(KeyError::new("path.cartesian", "needs a URDF robot (its tool frame and inverse kinematics)"));
        };
        let seed = c.seed.clone().unwrap_or_else(|| vec![0.0; robot.dof]);
        if seed.len() != robot.dof {
            return Err(KeyError::new(
                "path.cartesian.seed",
                format!("has {} values for a robot of {} joints", seed.len(), robot.dof),
            ));
        }
        if let Some(circle_spec) = &c.circle {
            scale = Some(circle_spec.radius);
        }
        let start = model.frame_pose(&seed, *frame, *offset).quaternion();
        let samples = cartesian_samples(c, start, resolve)?;
        let problem = IkProblem {
            model: model.clone(),
            frame: *frame,
            offset: *offset,
            samples,
            seed,
            options: IkOptions::default(),
        };
        solved.solve(problem).map_err(|e| match e {
            trajscale::Error::InvalidConfig { field: "path.points", reason } => {
                let what = match (&c.circle, &c.file) {
                    (Some(_), _) => "the circle's",
                    (None, Some(_)) => "the file's",
                    _ => "the polyline's",
                };
                KeyError::new("path.cartesian", format!("{what} {reason}"))
            }
            e => core("path.cartesian", e),
        })?
    } else {
        return Err(KeyError::new("path", "needs exactly one of paper_circle, waypoints, csv, cartesian"));
    };
    crate::limits::check_path(spec, robot.position_limits(), &path)?;
    let n = robot.dof;
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    path.eval(0.0, &mut q, &mut dq, &mut ddq);
    Ok(BuiltPath { path, start: q, scale })
}

/// The samples of `[path.cartesian]`, with the orientations its law gives (`start`: the tool
/// frame's orientation at the seed, `[x, y, z, w]`).
fn cartesian_samples(
    c: &CartesianSpec,
    start: [f64; 4],
    resolve: &dyn Fn(&str) -> PathBuf,
) -> KeyResult<CartesianSamples> {
    let law = c.orientation_law();
    let samples = match (&c.circle, &c.points, &c.file) {
        (Some(k), _, _) => {
            let samples = c.samples.unwrap_or(401);
            match law {
                OrientationLaw::Turning(from) => {
                    circle_turning(k.centre, k.radius, k.normal, c.duration, samples, from.unwrap_or(start))
                }
                _ => circle(k.centre, k.radius, k.normal, c.duration, samples),
            }
            .map_err(|e| core("path.cartesian.circle", e))?
        }
        (None, _, Some(file)) => {
            let file = resolve(file);
            return crate::pose_csv::read_pose_csv(&file, c.duration).map_err(|(row, message)| {
                let place = if row == 0 { String::new() } else { format!(" row {row}") };
                KeyError::new("path.cartesian.file", format!("{}{place}: {message}", file.display()))
            });
        }
        (None, points, None) => {
            let points = points.as_deref().unwrap_or_default();
            let per_segment = c.samples.unwrap_or(100);
            match &c.quaternions {
                Some(q) => polyline_poses(points, q, c.duration, per_segment),
                None => polyline(points, c.duration, per_segment),
            }
            .map_err(|e| core("path.cartesian.points", e))?
        }
    };
    let held = match law {
        OrientationLaw::Seed => start,
        OrientationLaw::Fixed(q) => q,
        _ => return Ok(samples),
    };
    samples.with_orientation(held).map_err(|e| core("path.cartesian.quaternion", e))
}

/// The error metric of `[error]`: the tool point or the joints, in % of a scale, mm or degrees;
/// `tool` is the tool point's map (a run shares it with its trace).
pub(crate) fn metric(
    settings: &Settings,
    robot: &Robot,
    path: &BuiltPath,
    tool: Rc<dyn TaskMap>,
) -> KeyResult<ErrorMetric<Rc<dyn TaskMap>>> {
    let e = &settings.error;
    let map: Rc<dyn TaskMap> = match e.space.as_str() {
        "joint" => Rc::new(JointSpace { dof: robot.dof }),
        "pose" => Rc::new(robot.pose_map(e.angle_scale.unwrap_or(1.0), e.combine.as_deref())?),
        _ => tool,
    };
    let scale = match e.unit.as_str() {
        // e = 100·d/scale: d in m gives mm with scale 0.1 m, d in rad gives degrees with 100·π/180.
        "mm" => 0.1,
        "deg" => 100.0 * PI / 180.0,
        _ => match (e.scale, path.scale, e.space.as_str()) {
            (Some(s), _, _) => s,
            (None, Some(s), "tool" | "pose") => s,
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

#[cfg(test)]
mod tests {
    use toml::Value;

    use crate::Scenario;

    const PANDA_CIRCLE: &str = include_str!("../../../python/trajscale/scenarios/panda_circle.toml");

    /// The shipped Panda circle, its robot read from a URDF file of the folder `base`.
    fn panda_circle(base: &std::path::Path) -> Scenario {
        let text = PANDA_CIRCLE.replace("name = \"panda\"", "urdf = \"panda.urdf\"\ntool_frame = \"panda_hand_tcp\"");
        Scenario::parse(&text, "panda_circle.toml", base).unwrap()
    }

    fn row(key: &str, value: Value) -> Vec<(String, Option<Value>)> {
        vec![(key.to_string(), Some(value))]
    }

    /// Runs that differ in what the inverse kinematics does not read share the scenario's solved
    /// path (one kept); a change of anything it reads (the seed, the samples, the circle, the tool point,
    /// the robot's URDF) is solved anew, as a fresh scenario solves it.
    #[test]
    fn a_solved_path_is_reused_only_for_the_same_problem() {
        let dir = std::env::temp_dir().join(format!("trajscale-solved-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let urdf = include_str!("../robots/panda.urdf");
        std::fs::write(dir.join("panda.urdf"), urdf).unwrap();
        let scenario = panda_circle(&dir);
        let run = scenario.find("semi_constant").unwrap();
        let base = scenario.prepare(run, run.settings.clone(), None).unwrap();
        assert_eq!(scenario.solved.kept().len(), 1);
        let same = [
            row("payload", Value::Float(1.0)),
            row("friction", Value::Float(3.0)),
            row("scaler.t_check", Value::Float(0.02)),
            row("controller.omega", Value::Float(20.0)),
        ];
        for prepared in scenario.variants(run, &same, None).unwrap() {
            assert!(prepared.unwrap().path() == base.path());
        }
        // Every run of the scenario (as `compare` prepares them): the same problem.
        for other in &scenario.runs {
            assert!(scenario.prepare(other, other.settings.clone(), None).unwrap().path() == base.path());
        }
        assert_eq!(scenario.solved.kept().len(), 1);
        let seed = [0.05, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785].map(Value::Float).to_vec();
        let changed = [
            row("path.cartesian.seed", Value::Array(seed)),
            row("path.cartesian.samples", Value::Integer(301)),
            row("path.cartesian.circle.radius", Value::Float(0.04)),
            row("robot.tool_offset", Value::Array(vec![Value::Float(0.0), Value::Float(0.0), Value::Float(0.01)])),
        ];
        for (k, change) in changed.iter().enumerate() {
            let kept = scenario.variants(run, std::slice::from_ref(change), None).unwrap().remove(0).unwrap();
            let fresh =
                panda_circle(&dir).variants(run, std::slice::from_ref(change), None).unwrap().remove(0).unwrap();
            assert!(kept.path() == fresh.path() && kept.path() != base.path(), "{change:?}");
            assert_eq!(scenario.solved.kept().len(), k + 2);
        }
        // The same settings on an edited URDF (a longer forearm): a new robot, a new solution.
        std::fs::write(dir.join("panda.urdf"), urdf.replacen("xyz=\"0 -0.316 0\"", "xyz=\"0 -0.326 0\"", 1)).unwrap();
        let edited = scenario.prepare(run, run.settings.clone(), None).unwrap();
        let fresh = panda_circle(&dir).prepare(run, run.settings.clone(), None).unwrap();
        assert!(edited.path() != base.path() && edited.path() == fresh.path());
        std::fs::remove_dir_all(&dir).ok();
    }
}
