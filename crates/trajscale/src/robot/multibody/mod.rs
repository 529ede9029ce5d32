//! Rigid-body dynamics of a robot read from URDF: a tree of revolute and prismatic joints (fixed
//! and locked joints merged into their parent body, mimic joints following their leader),
//! gravity `(0, 0, −9.81)` m/s² along the URDF world's z.
//!
//! The model is immutable after construction. Its algorithms work in a `Workspace` sized for
//! the model when it is built (Pinocchio's `Data`), so nothing allocates and there is no joint
//! ceiling. Coordinates are numbered depth first from the root, children by joint name, as
//! Pinocchio numbers them; a mimic joint is no coordinate. Joint friction, rotor inertia and
//! payloads unknown to the controller belong to the plant ([`crate::robot::PlantEffects`]).

mod algorithms;
mod ik;
mod pose;
mod spatial;
mod urdf;
mod xml_limits;

use std::fmt;
use std::sync::{Arc, Mutex, TryLockError};

use algorithms::Workspace;
pub use ik::{
    cartesian_path, circle, circle_turning, inverse_kinematics, polyline, polyline_poses, pose_inverse_kinematics,
    pose_path, CartesianSamples, IkOptions, MAX_CARTESIAN_SAMPLES,
};
pub use pose::{
    length_per_radian, quaternion_from_rotation, rotation_angle, rotation_from_quaternion, rotation_from_rpy,
    rotation_vector, slerp, FramePose, FramePoseMap, FrameRotation, PoseCombine,
};
use spatial::{Inertia, Pose, Vec3};
pub use urdf::UrdfOptions;

use super::magnitudes::{check_magnitude, check_result};
use super::{Dynamics, MAX_EFFORT, MAX_LENGTH, MAX_MASS, MAX_STATE};
use crate::error::{check_finite, check_len, check_non_negative, Error, Result};
use crate::metric::TaskMap;

/// Gravitational acceleration along the world's −z [m/s²].
pub const GRAVITY: f64 = 9.81;

/// A frame of a [`Multibody`] (one per URDF link), from [`Multibody::frame`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(usize);

/// What a coordinate's joint does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis [rad] (URDF revolute or continuous).
    Revolute,
    /// Translation along the axis [m].
    Prismatic,
}

/// A coordinate's URDF `<dynamics>`: viscous damping [N·m·s/rad or N·s/m] and Coulomb friction
/// [N·m or N], 0 where the URDF gives none (a mimic joint's are added to its leader's, through
/// its multiplier).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointDynamics {
    /// Viscous damping coefficient.
    pub damping: f64,
    /// Coulomb friction.
    pub friction: f64,
}

/// Something in the URDF the model accepted as given, but a user should know about.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// A link's rotational inertia has a negative principal moment within rounding of its
    /// largest one (Pinocchio loads it as is, and so does this model).
    NegativeInertia {
        /// The link.
        link: String,
        /// The negative principal moment [kg·m²].
        eigenvalue: f64,
        /// The largest principal moment's magnitude [kg·m²].
        scale: f64,
    },
    /// A link's principal moments break the triangle inequality `a + b ≥ c` that a real body
    /// obeys (kept as given: the dynamics stay well defined).
    InertiaTriangle {
        /// The link.
        link: String,
        /// The principal moments, ascending [kg·m²].
        moments: [f64; 3],
    },
    /// A negligible link's impossible rotational inertia was replaced by the nearest physical
    /// one (Pinocchio loads it as is).
    InertiaProjected {
        /// The link.
        link: String,
        /// Its principal moments as given, ascending [kg·m²].
        moments: [f64; 3],
        /// The robot's largest link moment [kg·m²].
        robot: f64,
    },
    /// The default tool frame was chosen among leaf links with as many coordinates above them.
    ToolFrameChoice {
        /// The chosen link.
        chosen: String,
        /// The other leaf links with as many coordinates.
        others: Vec<String>,
        /// Their number of coordinates.
        coordinates: usize,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::NegativeInertia { link, eigenvalue, scale } => write!(
                f,
                "link `{link}`: its rotational inertia has the eigenvalue {eigenvalue:.3e} kg·m² (largest {scale:.3e}), \
                 negative within rounding; kept as given"
            ),
            Warning::InertiaTriangle { link, moments: [a, b, c] } => write!(
                f,
                "link `{link}`: principal moments {a:.3e}, {b:.3e}, {c:.3e} kg·m² break the triangle inequality; kept as given"
            ),
            Warning::InertiaProjected { link, moments: [a, b, c], robot } => write!(
                f,
                "link `{link}`: principal moments {a:.3e}, {b:.3e}, {c:.3e} kg·m² are physically impossible; \
                 negligible against the robot's largest link moment {robot:.3e}, replaced by the nearest physical inertia"
            ),
            Warning::ToolFrameChoice { chosen, others, coordinates } => {
                let shown = others.iter().take(4).map(|o| format!("`{o}`")).collect::<Vec<_>>().join(", ");
                let more = if others.len() > 4 { format!(" and {} more", others.len() - 4) } else { String::new() };
                write!(
                    f,
                    "tool frame `{chosen}` chosen by default; {shown}{more} also end {coordinates} joints from the root \
                     (set `tool_frame` or `tip`, in a scenario robot.tool_frame or robot.tip, to choose)"
                )
            }
        }
    }
}

/// A body moved by one joint, with every link fixed (or locked) to it merged in.
#[derive(Debug, Clone, PartialEq)]
struct Body {
    /// Slot of the parent body: 0 for the world, `k + 1` for body `k` (always `< own slot`).
    parent: usize,
    kind: JointKind,
    /// Unit joint axis in the body frame: always `z`, the body frame being the URDF joint frame
    /// turned to it when the model is built (the algorithms rely on it).
    axis: Vec3,
    /// The joint frame at joint position 0 in the parent body's frame.
    placement: Pose,
    /// Inertia of the body's links, in the body frame.
    inertia: Inertia,
    /// The coordinate driving the joint: its position is `multiplier·q[coord] + offset` (1 and 0
    /// but for a mimic joint).
    coord: usize,
    multiplier: f64,
    offset: f64,
}

/// A named frame: a URDF link, rigidly attached to a body.
#[derive(Debug, Clone, PartialEq)]
struct Frame {
    /// Slot of its body (0: fixed to the world).
    slot: usize,
    /// The frame in its body's frame.
    placement: Pose,
}

/// The model's own [`Workspace`], made with it; a clone gets a new one. A call that finds it in
/// use by another thread (one model shared by threads calling at once) works in a temporary one,
/// which allocates: give each thread its own clone.
struct Scratch {
    bodies: usize,
    dof: usize,
    workspace: Mutex<Workspace>,
}

impl Scratch {
    fn new(bodies: usize, dof: usize) -> Self {
        Self { bodies, dof, workspace: Mutex::new(Workspace::new(bodies, dof)) }
    }
}

impl Clone for Scratch {
    fn clone(&self) -> Self {
        Self::new(self.bodies, self.dof)
    }
}

/// Buffers are no part of the model's value.
impl PartialEq for Scratch {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl fmt::Debug for Scratch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Workspace")
    }
}

/// A serial (or tree-shaped) robot's rigid-body model, built from URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct Multibody {
    name: String,
    /// One per moving joint (coordinates and mimic joints), parents first.
    bodies: Vec<Body>,
    /// Per coordinate: name, kind, `<dynamics>`, limits.
    joint_names: Vec<String>,
    kinds: Vec<JointKind>,
    dynamics: Vec<JointDynamics>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
    effort: Vec<f64>,
    frames: Vec<Frame>,
    frame_names: Vec<String>,
    tool: FrameId,
    warnings: Vec<Warning>,
    /// Whether any body is a mimic joint's (else body `k` is coordinate `k`, multiplier 1).
    mimic: bool,
    scratch: Scratch,
}

impl Multibody {
    /// Builds the model from a URDF document, every joint moving. Revolute, continuous,
    /// prismatic, fixed and mimic joints are supported; anything else (floating, planar, a loop,
    /// a massless moving link carrying mass, an impossible inertia) is an
    /// [`Error::InvalidConfig`] naming the joint or link (`urdf`, `urdf.joint`, `urdf.link`).
    pub fn from_urdf_str(xml: &str) -> Result<Self> {
        urdf::parse(xml, &UrdfOptions::default())
    }

    /// Builds the model of a sub-chain of a URDF document, with locked joints and a tool frame
    /// (see [`UrdfOptions`]); errors as [`Multibody::from_urdf_str`], and on bad options naming
    /// `urdf.base`, `urdf.tip`, `urdf.locked` or `urdf.tool_frame`.
    pub fn from_urdf_str_with(xml: &str, options: &UrdfOptions) -> Result<Self> {
        urdf::parse(xml, options)
    }

    /// The URDF robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Names of the coordinates' joints, in coordinate order (depth first from the root, as
    /// Pinocchio; mimic, fixed and locked joints are no coordinates).
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// What each coordinate's joint does (`len = dof`).
    pub fn joint_kinds(&self) -> &[JointKind] {
        &self.kinds
    }

    /// Each coordinate's URDF `<dynamics>` (`len = dof`), for a plant's friction.
    pub fn joint_dynamics(&self) -> &[JointDynamics] {
        &self.dynamics
    }

    /// What the URDF held that the model accepted as given but a user should know (e.g. an
    /// inertia negative within rounding), in file order.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// Names of the frames: every URDF link, depth first from the root.
    pub fn frame_names(&self) -> &[String] {
        &self.frame_names
    }

    /// The frame of the link called `name`; an error names it if there is none.
    pub fn frame(&self, name: &str) -> Result<FrameId> {
        match self.frame_names.iter().position(|f| f == name) {
            Some(k) => Ok(FrameId(k)),
            None => Err(Error::invalid(
                "frame",
                format!("robot `{}` has no frame `{name}` (frames: {})", self.name, self.frame_names.join(", ")),
            )),
        }
    }

    /// The tool frame: [`UrdfOptions::tool_frame`], else the chain's tip link
    /// ([`UrdfOptions::tip`]), else the last link depth first (the tip of a serial chain).
    pub fn tool_frame(&self) -> FrameId {
        self.tool
    }

    /// The name of [`Multibody::tool_frame`].
    pub fn tool_frame_name(&self) -> &str {
        &self.frame_names[self.tool.0]
    }

    /// Joint position limits `(lower, upper)` [rad or m] (`len = dof` each; ±∞ for continuous).
    pub fn position_limits(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }

    /// Joint velocity limits [rad/s or m/s] (`len = dof`; ∞ where the URDF gives none).
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity
    }

    /// Joint effort limits [N·m or N] (`len = dof`; ∞ where the URDF gives none).
    pub fn torque_limits(&self) -> &[f64] {
        &self.effort
    }

    /// Inverse dynamics (recursive Newton–Euler): `τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q)` [N·m or N]
    /// into `tau`. Every slice has `len = dof`. Allocates nothing.
    pub fn inverse_dynamics(&self, q: &[f64], dq: &[f64], ddq: &[f64], tau: &mut [f64]) -> Result<()> {
        self.check_state(q, dq)?;
        check_len("ddq", self.dof(), ddq.len())?;
        check_len("tau", self.dof(), tau.len())?;
        check_magnitude("ddq", ddq, MAX_EFFORT)?;
        self.with_workspace(|ws| self.rnea(ws, q, Some(dq), Some(ddq), tau));
        check_result("tau", tau)
    }

    /// Forward dynamics: the accelerations `q̈` [rad/s² or m/s²] under joint forces `tau`, into
    /// `ddq`. Every slice has `len = dof`. Allocates nothing.
    pub fn forward_dynamics(&self, q: &[f64], dq: &[f64], tau: &[f64], ddq: &mut [f64]) -> Result<()> {
        self.check_state(q, dq)?;
        check_len("tau", self.dof(), tau.len())?;
        check_len("ddq", self.dof(), ddq.len())?;
        check_magnitude("tau", tau, MAX_EFFORT)?;
        if self.with_workspace(|ws| self.accelerations(ws, q, dq, tau, None, ddq)) {
            check_result("ddq", ddq)
        } else {
            Err(Error::invalid("mass_matrix", "not positive definite"))
        }
    }

    /// Position [m] of the point at `offset` [m] in `frame`'s coordinates, in the world, at joint
    /// positions `q` (`len = dof`). Allocates nothing. Unchecked like the [`Dynamics`] methods:
    /// `q` of the wrong length or a frame of another model may panic.
    pub fn frame_position(&self, q: &[f64], frame: FrameId, offset: [f64; 3], out: &mut [f64; 3]) {
        *out = self.point_position(q, frame, offset);
    }

    /// Linear Jacobian `∂p/∂q` (3 × dof, row-major into `out`, `len = 3·dof`) of the point of
    /// [`Multibody::frame_position`], in world-aligned axes [m/rad or 1]. Allocates nothing.
    pub fn frame_jacobian(&self, q: &[f64], frame: FrameId, offset: [f64; 3], out: &mut [f64]) {
        let mut p = [0.0; 3];
        self.point_kinematics(q, frame, offset, &mut p, Some(out));
    }

    /// A copy with a point mass `mass` [kg] (≥ 0) at `offset` [m] in `frame`'s coordinates,
    /// carried by the body the frame is fixed to.
    pub fn with_payload(&self, mass: f64, frame: FrameId, offset: [f64; 3]) -> Result<Multibody> {
        check_non_negative("payload.mass", &[mass])?;
        check_magnitude("payload.mass", &[mass], MAX_MASS)?;
        check_magnitude("payload.offset", &offset, MAX_LENGTH)?;
        let Some(f) = self.frames.get(frame.0) else {
            return Err(Error::invalid(
                "payload.frame",
                format!("frame {} does not exist in `{}`", frame.0, self.name),
            ));
        };
        if f.slot == 0 {
            return Err(Error::invalid(
                "payload.frame",
                format!(
                    "frame `{}` is fixed to the world; a payload there moves with no joint",
                    self.frame_names[frame.0]
                ),
            ));
        }
        let mut model = self.clone();
        let body = &mut model.bodies[f.slot - 1];
        body.inertia = body.inertia.add(&Inertia::new(mass, f.placement.point(offset), &[[0.0; 3]; 3]));
        Ok(model)
    }

    /// Runs `f` in the model's workspace (a temporary one if another thread holds it).
    fn with_workspace<R>(&self, f: impl FnOnce(&mut Workspace) -> R) -> R {
        match self.scratch.workspace.try_lock() {
            Ok(mut ws) => f(&mut ws),
            Err(TryLockError::Poisoned(p)) => f(&mut p.into_inner()),
            Err(TryLockError::WouldBlock) => f(&mut Workspace::new(self.bodies.len(), self.dof())),
        }
    }

    /// Lengths and finiteness of `q`, `dq`.
    fn check_state(&self, q: &[f64], dq: &[f64]) -> Result<()> {
        check_len("q", self.dof(), q.len())?;
        check_len("dq", self.dof(), dq.len())?;
        check_magnitude("q", q, MAX_STATE)?;
        check_magnitude("dq", dq, MAX_STATE)
    }
}

impl Dynamics for Multibody {
    fn dof(&self) -> usize {
        self.joint_names.len()
    }

    fn mass_matrix(&self, q: &[f64], out: &mut [f64]) {
        self.with_workspace(|ws| {
            self.poses(ws, q);
            self.crba_at(ws, out);
        });
    }

    fn bias(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        self.with_workspace(|ws| self.rnea(ws, q, Some(dq), None, out));
    }

    fn mass_and_bias(&self, q: &[f64], dq: &[f64], mass: &mut [f64], bias: &mut [f64]) {
        self.with_workspace(|ws| self.crba_and_bias(ws, q, dq, mass, bias));
    }

    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        self.with_workspace(|ws| self.rnea(ws, q, None, None, out));
    }

    /// RNEA; `mass` unused.
    fn torque(&self, q: &[f64], dq: &[f64], ddq: &[f64], _mass: &mut [f64], tau: &mut [f64]) {
        self.with_workspace(|ws| self.rnea(ws, q, Some(dq), Some(ddq), tau));
    }

    /// The articulated-body algorithm (CRBA and Cholesky with mimic joints); `mass` unused.
    fn shifted_accelerations(
        &self,
        q: &[f64],
        dq: &[f64],
        tau: &mut [f64],
        shift: &mut [f64],
        _mass: &mut [f64],
        ddq: &mut [f64],
    ) -> bool {
        self.with_workspace(|ws| self.accelerations(ws, q, dq, tau, Some(shift), ddq))
    }

    /// A rigid body's bias is quadratic in `q̇`: no linear part.
    fn velocity_linear(&self, _q: &[f64], _dq: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// The world position [m] of a point fixed in a frame of a shared model: a [`TaskMap`] of
/// dimension 3 (e.g. the tool point for a task-space error).
#[derive(Debug, Clone)]
pub struct FramePoint {
    model: Arc<Multibody>,
    frame: FrameId,
    offset: [f64; 3],
}

impl FramePoint {
    /// The point at `offset` [m] in the coordinates of the frame called `frame`.
    pub fn new(model: Arc<Multibody>, frame: &str, offset: [f64; 3]) -> Result<Self> {
        check_finite("offset", &offset)?;
        let frame = model.frame(frame)?;
        Ok(Self { model, frame, offset })
    }

    /// The model.
    pub fn model(&self) -> &Multibody {
        &self.model
    }
}

impl TaskMap for FramePoint {
    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn dim(&self) -> usize {
        3
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        let mut p = [0.0; 3];
        self.model.frame_position(q, self.frame, self.offset, &mut p);
        out.copy_from_slice(&p);
    }
}
