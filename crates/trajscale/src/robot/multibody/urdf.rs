//! URDF → [`Multibody`]: checks the kinematic tree, picks the moving sub-chain, merges links on
//! fixed and locked joints into their parent body (keeping them as named frames), ties mimic
//! joints to their leader and numbers the coordinates as Pinocchio does.
//!
//! Pinocchio reads URDF through urdfdom, which keeps a link's child joints in a map keyed by
//! name; its depth-first walk therefore visits the children of each link sorted by joint name.

use std::collections::{BTreeMap, HashMap, HashSet};

use urdf_rs::{Joint, JointType, Link, Robot};

use super::spatial::{
    cross, dot, mat_mul, rotate_tensor, rpy_rotation, scale, symmetric_eigenvalues, transpose, Inertia, Mat3, Pose,
    Vec3,
};
use super::{Body, Frame, FrameId, JointDynamics, JointKind, Multibody, Scratch, Warning};
use crate::error::{Error, Result};
use crate::robot::{cholesky_solve, Dynamics, MAX_INERTIA, MAX_LENGTH, MAX_MASS};

/// Which part of a URDF robot moves, as Pinocchio's `buildReducedModel` takes it: every joint
/// that is not a coordinate is rigid at its position (its links' mass stays in the model).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UrdfOptions {
    /// The link the moving chain starts from (default: the root link); joints above it are rigid.
    pub base: Option<String>,
    /// The link the moving chain ends at (default: none, every joint below `base` moves); joints
    /// off the path from `base` to `tip` are rigid. It is also the default tool frame.
    pub tip: Option<String>,
    /// Joints held rigid at the given position [rad or m]; the other rigid ones are at 0 (a rigid
    /// mimic joint follows its leader's position).
    pub locked: BTreeMap<String, f64>,
    /// The tool frame (a link; default the tip, else the last link depth first).
    pub tool_frame: Option<String>,
}

/// Largest negative principal moment of a link's rotational inertia accepted (with a
/// [`Warning`]) as rounding, relative to its largest moment: a URDF written with three
/// significant digits errs by up to 5e-4 of its largest entry.
const INERTIA_ROUNDING: f64 = 1e-3;

/// Parses a URDF document (no file I/O: the caller reads the file).
pub(super) fn parse(xml: &str, options: &UrdfOptions) -> Result<Multibody> {
    super::xml_limits::check(xml)?;
    let robot = urdf_rs::read_from_string(xml).map_err(|e| {
        // urdf-rs does not say where a number is bad; the streaming pass finds it.
        let reason = super::xml_limits::bad_number(xml).unwrap_or_else(|| e.to_string().chars().take(300).collect());
        Error::invalid("urdf", format!("not a valid URDF: {reason}"))
    })?;
    let tree = Tree::new(&robot)?;
    let roles = tree.roles(&robot, options)?;
    let model = tree.build(robot.name.clone(), &roles, options)?;
    check_massless_bodies(&model)?;
    check_mass_matrix(&model)?;
    Ok(model)
}

/// What a joint is in the model.
#[derive(Debug, Clone, PartialEq)]
enum Role {
    /// A coordinate.
    Coordinate,
    /// Moves with `multiplier·q(leader) + offset` (the leader a coordinate).
    Mimic { leader: String, multiplier: f64, offset: f64 },
    /// Held at this position [rad or m] (0 for a fixed joint).
    Rigid(f64),
}

/// The links and, for each, its child joints sorted by name.
struct Tree<'a> {
    links: HashMap<&'a str, &'a Link>,
    joints: HashMap<&'a str, &'a Joint>,
    /// Each link's parent joint (none for the root).
    parent_of: HashMap<&'a str, &'a Joint>,
    children: HashMap<&'a str, Vec<&'a Joint>>,
    root: &'a str,
}

impl<'a> Tree<'a> {
    /// Checks names, joint types, parents and connectivity: one root, every link reached once.
    fn new(robot: &'a Robot) -> Result<Self> {
        let mut links = HashMap::new();
        for link in &robot.links {
            if links.insert(link.name.as_str(), link).is_some() {
                return Err(Error::invalid("urdf.link", format!("link `{}` is defined twice", link.name)));
            }
        }
        let mut parent_of: HashMap<&str, &Joint> = HashMap::new();
        let mut children: HashMap<&str, Vec<&Joint>> = HashMap::new();
        let mut joints = HashMap::new();
        for joint in &robot.joints {
            let name = joint.name.as_str();
            if joints.insert(name, joint).is_some() {
                return Err(Error::invalid("urdf.joint", format!("joint `{name}` is defined twice")));
            }
            check_joint_type(joint)?;
            let (parent, child) = (joint.parent.link.as_str(), joint.child.link.as_str());
            for (role, link) in [("parent", parent), ("child", child)] {
                if !links.contains_key(link) {
                    return Err(Error::invalid(
                        "urdf.joint",
                        format!("joint `{name}`: its {role} link `{link}` is not defined"),
                    ));
                }
            }
            if parent == child {
                return Err(Error::invalid("urdf.joint", format!("joint `{name}` connects link `{parent}` to itself")));
            }
            if let Some(first) = parent_of.insert(child, joint) {
                return Err(Error::invalid(
                    "urdf.link",
                    format!("link `{child}` has two parent joints, `{}` and `{name}` (a closed loop)", first.name),
                ));
            }
            children.entry(parent).or_default().push(joint);
        }
        for list in children.values_mut() {
            list.sort_by(|a, b| a.name.cmp(&b.name));
        }
        let roots: Vec<&str> =
            robot.links.iter().map(|l| l.name.as_str()).filter(|l| !parent_of.contains_key(l)).collect();
        let root = match roots[..] {
            [root] => root,
            [] if robot.links.is_empty() => return Err(Error::invalid("urdf.link", "the robot has no links")),
            [] => return Err(Error::invalid("urdf.link", "every link has a parent joint: the joints form a loop")),
            _ => {
                return Err(Error::invalid(
                    "urdf.link",
                    format!("links `{}` have no parent joint; a robot has exactly one root link", roots.join("`, `")),
                ))
            }
        };
        let tree = Tree { links, joints, parent_of, children, root };
        tree.check_connected(robot)?;
        Ok(tree)
    }

    /// Every link must be reached from the root (links on a loop of joints are not).
    fn check_connected(&self, robot: &Robot) -> Result<()> {
        let mut reached = HashSet::new();
        let mut stack = vec![self.root];
        while let Some(link) = stack.pop() {
            reached.insert(link);
            stack.extend(self.children.get(link).into_iter().flatten().map(|j| j.child.link.as_str()));
        }
        match robot.links.iter().find(|l| !reached.contains(l.name.as_str())) {
            Some(l) => Err(Error::invalid(
                "urdf.link",
                format!("link `{}` is not connected to the root link `{}` (its joints form a loop)", l.name, self.root),
            )),
            None => Ok(()),
        }
    }

    /// The link called `name`, or an error under `field` listing the links.
    fn link(&self, field: &'static str, name: &str) -> Result<&'a str> {
        match self.links.get_key_value(name) {
            Some((link, _)) => Ok(link),
            None => {
                let mut names: Vec<&str> = self.links.keys().copied().collect();
                names.sort_unstable();
                Err(Error::invalid(field, format!("the robot has no link `{name}` (links: {})", names.join(", "))))
            }
        }
    }

    /// Names of the joints below `link`.
    fn joints_below(&self, link: &'a str) -> HashSet<&'a str> {
        let mut below = HashSet::new();
        let mut stack = vec![link];
        while let Some(link) = stack.pop() {
            for joint in self.children.get(link).into_iter().flatten() {
                below.insert(joint.name.as_str());
                stack.push(joint.child.link.as_str());
            }
        }
        below
    }

    /// The moving chain of `options`: the joints from `base` down to `tip` (or all below `base`).
    fn chain(&self, options: &UrdfOptions) -> Result<HashSet<&'a str>> {
        let base = match &options.base {
            Some(base) => self.link("urdf.base", base)?,
            None => self.root,
        };
        let Some(tip) = &options.tip else { return Ok(self.joints_below(base)) };
        let tip = self.link("urdf.tip", tip)?;
        let mut chain = HashSet::new();
        let mut link = tip;
        while link != base {
            let Some(joint) = self.parent_of.get(link) else {
                return Err(Error::invalid("urdf.tip", format!("link `{tip}` is not below the base link `{base}`")));
            };
            chain.insert(joint.name.as_str());
            link = joint.parent.link.as_str();
        }
        Ok(chain)
    }

    /// Each joint's role under `options` (every joint named, each lock checked).
    fn roles(&self, robot: &'a Robot, options: &UrdfOptions) -> Result<HashMap<&'a str, Role>> {
        let chain = self.chain(options)?;
        for (name, value) in &options.locked {
            self.check_lock(name, *value)?;
        }
        let mut roles = HashMap::new();
        for joint in &robot.joints {
            let name = joint.name.as_str();
            let role = match (joint.joint_type == JointType::Fixed, options.locked.get(name)) {
                (true, _) => Role::Rigid(0.0),
                (false, Some(value)) => Role::Rigid(*value),
                (false, None) if joint.mimic.is_none() && chain.contains(name) => Role::Coordinate,
                (false, None) => Role::Rigid(0.0),
            };
            roles.insert(name, role);
        }
        // A mimic joint follows its leader if that is a coordinate, else is rigid where it puts it.
        for joint in robot.joints.iter().filter(|j| j.joint_type != JointType::Fixed) {
            let Some(mimic) = &joint.mimic else { continue };
            let (leader, multiplier, offset) = self.leader(joint, mimic)?;
            let role = match roles[leader] {
                Role::Coordinate => Role::Mimic { leader: leader.to_string(), multiplier, offset },
                Role::Rigid(value) => Role::Rigid(multiplier * value + offset),
                Role::Mimic { .. } => unreachable!("a leader is no mimic joint (checked)"),
            };
            roles.insert(joint.name.as_str(), role);
        }
        Ok(roles)
    }

    /// A lock: a known, moving, non-mimic joint, at a finite position within its limits.
    fn check_lock(&self, name: &str, value: f64) -> Result<()> {
        let Some(joint) = self.joints.get(name) else {
            return Err(Error::invalid("urdf.locked", format!("the robot has no joint `{name}`")));
        };
        if joint.joint_type == JointType::Fixed {
            return Err(Error::invalid("urdf.locked", format!("joint `{name}` is fixed; there is nothing to lock")));
        }
        if let Some(mimic) = &joint.mimic {
            return Err(Error::invalid(
                "urdf.locked",
                format!("joint `{name}` mimics `{}`; lock `{}` instead", mimic.joint, mimic.joint),
            ));
        }
        let (lower, upper, _, _) = limits(joint)?;
        if !(value.is_finite() && lower <= value && value <= upper) {
            return Err(Error::invalid(
                "urdf.locked",
                format!("joint `{name}` locked at {value}, outside its limits [{lower}, {upper}]"),
            ));
        }
        Ok(())
    }

    /// The leader of a mimic joint (a moving joint, no mimic itself), multiplier and offset.
    fn leader(&self, joint: &Joint, mimic: &urdf_rs::Mimic) -> Result<(&'a str, f64, f64)> {
        let name = &joint.name;
        let (multiplier, offset) = (mimic.multiplier.unwrap_or(1.0), mimic.offset.unwrap_or(0.0));
        if !(multiplier.is_finite() && offset.is_finite()) {
            return Err(Error::invalid(
                "urdf.joint",
                format!("joint `{name}`: mimic multiplier {multiplier} and offset {offset} must be finite"),
            ));
        }
        let problem = match self.joints.get(mimic.joint.as_str()) {
            None => "which is not a joint of the robot",
            Some(l) if l.joint_type == JointType::Fixed => "which is fixed",
            Some(l) if l.mimic.is_some() => "itself a mimic joint (mimic the first leader instead)",
            Some(l) => return Ok((l.name.as_str(), multiplier, offset)),
        };
        Err(Error::invalid("urdf.joint", format!("joint `{name}` mimics `{}`, {problem}", mimic.joint)))
    }

    /// Walks the tree depth first (children by joint name), numbering the coordinates and
    /// merging each link into the body of the nearest moving joint above it (or the world).
    fn build(&self, name: String, roles: &HashMap<&str, Role>, options: &UrdfOptions) -> Result<Multibody> {
        let mut b = Builder::default();
        // (link, the moving joint above it if any, slot of the body above (0 = world, k + 1 = body
        // k), the link's or joint's placement in that body). Bodies are numbered when popped, so
        // in depth-first preorder; an explicit stack, so that a long chain cannot overflow.
        let mut stack: Vec<(&str, Option<&Joint>, usize, Pose)> = vec![(self.root, None, 0, Pose::IDENTITY)];
        while let Some((link, joint, above, placement)) = stack.pop() {
            let (slot, placement) = match joint {
                Some(joint) => b.add_body(joint, &roles[joint.name.as_str()], above, placement)?,
                None => (above, placement),
            };
            b.frames.push(Frame { slot, placement });
            b.frame_names.push(link.to_owned());
            // Every link's inertial is checked; those fixed to the world move with no joint.
            let inertia = link_inertia(self.links[link], &mut b.warnings)?;
            if slot > 0 {
                let body = &mut b.bodies[slot - 1];
                body.inertia = body.inertia.add(&inertia.expressed_out(&placement));
            }
            // Pushed in reverse so that the children are popped in name order.
            for joint in self.children.get(link).into_iter().flatten().rev() {
                let mut origin =
                    placement.compose(&pose(&joint.origin.xyz, &joint.origin.rpy, "urdf.joint", &joint.name)?);
                let role = &roles[joint.name.as_str()];
                if let (Role::Rigid(value), false) = (role, joint.joint_type == JointType::Fixed) {
                    let (body, link) = moving_body(joint, above, origin)?;
                    origin = body.pose(*value).compose(&link);
                }
                let moving = (!matches!(role, Role::Rigid(_))).then_some(*joint);
                stack.push((joint.child.link.as_str(), moving, slot, origin));
            }
        }
        b.finish(name, options)
    }
}

/// The model as [`Tree::build`] assembles it.
#[derive(Default)]
struct Builder {
    bodies: Vec<Body>,
    frames: Vec<Frame>,
    frame_names: Vec<String>,
    joint_names: Vec<String>,
    kinds: Vec<JointKind>,
    dynamics: Vec<JointDynamics>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
    effort: Vec<f64>,
    /// Mimic bodies: (body index, leader, the joint's own `<dynamics>`).
    followers: Vec<(usize, String, JointDynamics)>,
    warnings: Vec<Warning>,
}

fn joint_dynamics(joint: &Joint) -> JointDynamics {
    joint
        .dynamics
        .as_ref()
        .map_or_else(JointDynamics::default, |d| JointDynamics { damping: d.damping, friction: d.friction })
}

impl Builder {
    /// Adds the body of a coordinate or mimic joint placed at `origin` in body slot `above`;
    /// returns its slot.
    /// Adds the body moved by `joint`: its slot and the joint's child link's frame in it.
    fn add_body(&mut self, joint: &Joint, role: &Role, above: usize, origin: Pose) -> Result<(usize, Pose)> {
        let (mut body, link) = moving_body(joint, above, origin)?;
        match role {
            Role::Coordinate => {
                let (lower, upper, velocity, effort) = limits(joint)?;
                body.coord = self.joint_names.len();
                self.joint_names.push(joint.name.clone());
                self.kinds.push(body.kind);
                self.dynamics.push(joint_dynamics(joint));
                self.lower.push(lower);
                self.upper.push(upper);
                self.velocity.push(velocity);
                self.effort.push(effort);
            }
            Role::Mimic { leader, multiplier, offset } => {
                (body.multiplier, body.offset) = (*multiplier, *offset);
                self.followers.push((self.bodies.len(), leader.clone(), joint_dynamics(joint)));
            }
            Role::Rigid(_) => unreachable!("rigid joints are merged, not bodies"),
        }
        self.bodies.push(body);
        Ok((self.bodies.len(), link))
    }

    /// Ties the mimic joints to their leaders' coordinates (a follower's friction acts on the
    /// leader through the multiplier) and picks the tool frame.
    fn finish(mut self, name: String, options: &UrdfOptions) -> Result<Multibody> {
        for (k, leader, own) in std::mem::take(&mut self.followers) {
            let Some(coord) = self.joint_names.iter().position(|n| *n == leader) else {
                unreachable!("a mimic body's leader is a coordinate (its role says so)")
            };
            let body = &mut self.bodies[k];
            body.coord = coord;
            let m = body.multiplier;
            self.dynamics[coord].damping += m * m * own.damping;
            self.dynamics[coord].friction += m.abs() * own.friction;
        }
        let tool = match options.tool_frame.as_ref().or(options.tip.as_ref()) {
            Some(tool) => match self.frame_names.iter().position(|f| f == tool) {
                Some(k) => k,
                None => {
                    return Err(Error::invalid(
                        "urdf.tool_frame",
                        format!("the robot has no link `{tool}` (links: {})", self.frame_names.join(", ")),
                    ))
                }
            },
            None => self.frame_names.len() - 1,
        };
        let scratch = Scratch::new(self.bodies.len(), self.joint_names.len());
        let mimic = self.bodies.len() > self.joint_names.len();
        Ok(Multibody {
            name,
            bodies: self.bodies,
            joint_names: self.joint_names,
            kinds: self.kinds,
            dynamics: self.dynamics,
            lower: self.lower,
            upper: self.upper,
            velocity: self.velocity,
            effort: self.effort,
            frames: self.frames,
            frame_names: self.frame_names,
            tool: FrameId(tool),
            warnings: self.warnings,
            mimic,
            scratch,
        })
    }
}

/// Only revolute, continuous, prismatic and fixed joints (a moving one may mimic another).
fn check_joint_type(joint: &Joint) -> Result<()> {
    let name = &joint.name;
    let unsupported = match joint.joint_type {
        JointType::Revolute | JointType::Continuous | JointType::Prismatic | JointType::Fixed => None,
        JointType::Floating => Some("floating"),
        JointType::Planar => Some("planar"),
        JointType::Spherical => Some("spherical"),
    };
    if let Some(kind) = unsupported {
        return Err(Error::invalid(
            "urdf.joint",
            format!("joint `{name}` is {kind}; only revolute, continuous, prismatic and fixed joints are supported"),
        ));
    }
    Ok(())
}

/// The body moved by a revolute, continuous or prismatic `joint` placed at `origin` in the body
/// in `parent` (slot), and the joint's child link's frame in the body's; the inertia is added as
/// the links are merged. The body frame is the joint frame turned so that the joint's axis is its
/// z (the algorithms rely on it, as Pinocchio's `JointModelRevoluteZ`): the turn is exact for an
/// axis along a coordinate axis (a signed permutation), so most URDFs keep their numbers.
fn moving_body(joint: &Joint, parent: usize, origin: Pose) -> Result<(Body, Pose)> {
    let kind = if joint.joint_type == JointType::Prismatic { JointKind::Prismatic } else { JointKind::Revolute };
    let axis = *joint.axis.xyz;
    let norm = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(Error::invalid("urdf.joint", format!("joint `{}` has axis {axis:?}, not a direction", joint.name)));
    }
    let turn = z_to(scale(1.0 / norm, axis));
    let body = Body {
        parent,
        kind,
        axis: [0.0, 0.0, 1.0],
        placement: Pose { rot: mat_mul(&origin.rot, &turn), pos: origin.pos },
        inertia: Inertia::ZERO,
        coord: 0,
        multiplier: 1.0,
        offset: 0.0,
    };
    Ok((body, Pose { rot: transpose(&turn), pos: [0.0; 3] }))
}

/// A rotation taking `z` to the unit `axis` (its columns: a unit `x` normal to the axis, `axis ×
/// x`, `axis`), `x` taken from the coordinate axis least aligned with `axis`.
fn z_to(axis: Vec3) -> Mat3 {
    let least = (0..3).min_by(|&i, &j| axis[i].abs().total_cmp(&axis[j].abs())).unwrap_or(0);
    let mut x = scale(-axis[least], axis);
    x[least] += 1.0;
    let x = scale(1.0 / dot(x, x).sqrt(), x);
    let y = cross(axis, x);
    [[x[0], y[0], axis[0]], [x[1], y[1], axis[1]], [x[2], y[2], axis[2]]]
}

/// `(lower, upper, velocity, effort)`: ±∞ positions for a continuous joint, and ∞ velocity and
/// effort for one without `<limit>`. A revolute or prismatic joint must have a `<limit>`.
fn limits(joint: &Joint) -> Result<(f64, f64, f64, f64)> {
    let (l, name) = (&joint.limit, &joint.name);
    // urdf-rs gives an absent `<limit>` as all zeros (before URDF 1.2).
    let absent = l.lower == 0.0 && l.upper == 0.0 && l.velocity == 0.0 && l.effort == 0.0;
    if joint.joint_type == JointType::Continuous {
        let (v, e) = if absent { (f64::INFINITY, f64::INFINITY) } else { (l.velocity, l.effort) };
        check_rates(name, v, e)?;
        return Ok((f64::NEG_INFINITY, f64::INFINITY, v, e));
    }
    if absent {
        return Err(Error::invalid(
            "urdf.joint",
            format!("joint `{name}` has no <limit> (lower, upper, velocity and effort are required)"),
        ));
    }
    if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
        return Err(Error::invalid(
            "urdf.joint",
            format!("joint `{name}` has limits [{}, {}]; need lower ≤ upper", l.lower, l.upper),
        ));
    }
    check_rates(name, l.velocity, l.effort)?;
    Ok((l.lower, l.upper, l.velocity, l.effort))
}

fn check_rates(name: &str, velocity: f64, effort: f64) -> Result<()> {
    if velocity.is_nan() || velocity < 0.0 || effort.is_nan() || effort < 0.0 {
        return Err(Error::invalid(
            "urdf.joint",
            format!("joint `{name}` has velocity limit {velocity} and effort limit {effort}; both must be ≥ 0"),
        ));
    }
    Ok(())
}

/// A finite `<origin>`.
fn pose(xyz: &Vec3, rpy: &Vec3, field: &'static str, owner: &str) -> Result<Pose> {
    if xyz.iter().chain(rpy).any(|v| !v.is_finite()) {
        return Err(Error::invalid(field, format!("`{owner}` has a non-finite <origin> (xyz {xyz:?}, rpy {rpy:?})")));
    }
    if xyz.iter().any(|v| v.abs() > MAX_LENGTH) {
        return Err(Error::invalid(field, format!("`{owner}`: <origin> xyz {xyz:?} is beyond ±{MAX_LENGTH:e} m")));
    }
    Ok(Pose { rot: rpy_rotation(*rpy), pos: *xyz })
}

/// A link's `<inertial>` in the link's frame: finite, mass ≥ 0, rotational inertia positive
/// semi-definite up to rounding ([`INERTIA_ROUNDING`] of its largest principal moment: accepted
/// with a [`Warning`], as are moments that break the triangle inequality). A link without
/// `<inertial>` has zero inertia.
fn link_inertia(link: &Link, warnings: &mut Vec<Warning>) -> Result<Inertia> {
    let (inertial, name) = (&link.inertial, &link.name);
    let i = &inertial.inertia;
    let ic: Mat3 = [[i.ixx, i.ixy, i.ixz], [i.ixy, i.iyy, i.iyz], [i.ixz, i.iyz, i.izz]];
    let mass = inertial.mass.value;
    if !mass.is_finite() || mass < 0.0 || ic.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "urdf.link",
            format!("link `{name}`: mass {mass} and inertia {ic:?} must be finite, mass ≥ 0"),
        ));
    }
    if mass > MAX_MASS || ic.iter().flatten().any(|v| v.abs() > MAX_INERTIA) {
        return Err(Error::invalid(
            "urdf.link",
            format!(
                "link `{name}`: mass {mass:e} kg or an inertia entry beyond {MAX_MASS:e} kg, {MAX_INERTIA:e} kg·m²"
            ),
        ));
    }
    let moments = symmetric_eigenvalues(&ic);
    let [low, mid, high] = moments;
    let scale = high.abs().max(low.abs());
    let tolerance = INERTIA_ROUNDING * scale;
    if low < -tolerance {
        return Err(Error::invalid(
            "urdf.link",
            format!(
                "link `{name}`: its rotational inertia has the eigenvalue {low:.3e} kg·m² (largest {high:.3e}), \
                 physically impossible (a rotational inertia has no negative principal moment)"
            ),
        ));
    }
    if low < 0.0 {
        warnings.push(Warning::NegativeInertia { link: name.clone(), eigenvalue: low, scale });
    } else if low + mid < high - tolerance {
        warnings.push(Warning::InertiaTriangle { link: name.clone(), moments });
    }
    let frame = pose(&inertial.origin.xyz, &inertial.origin.rpy, "urdf.link", name)?;
    // The inertia is given about the centre of mass, in the axes of `<inertial><origin>`.
    Ok(Inertia::new(mass, frame.pos, &rotate_tensor(&frame.rot, &ic)))
}

/// A body without mass or inertia (no `<inertial>` on its link or any link fixed to it) that
/// carries links with mass further down is almost surely a forgotten `<inertial>`.
fn check_massless_bodies(model: &Multibody) -> Result<()> {
    let n = model.bodies.len();
    let mut carried = vec![0.0; n];
    for k in (0..n).rev() {
        let body = &model.bodies[k];
        let total = carried[k] + body.inertia.mass;
        if body.parent > 0 {
            carried[body.parent - 1] += total;
        }
        if body.inertia.is_zero() && carried[k] > 0.0 {
            let link = &model.frame_names[model.frames.iter().position(|f| f.slot == k + 1).unwrap_or(0)];
            return Err(Error::invalid(
                "urdf.link",
                format!(
                    "link `{link}` (moved by joint `{}`) has no <inertial> but carries {:.6} kg of links below it",
                    model.joint_names[body.coord], carried[k]
                ),
            ));
        }
    }
    Ok(())
}

/// The mass matrix must be positive definite: every joint moves some mass or inertia about its
/// axis. Checked at `q = 0` clamped into the limits.
fn check_mass_matrix(model: &Multibody) -> Result<()> {
    let n = model.dof();
    let q: Vec<f64> = (0..n).map(|k| 0.0f64.clamp(model.lower[k], model.upper[k])).collect();
    let mut m = vec![0.0; n * n];
    model.mass_matrix(&q, &mut m);
    // The first joint whose pivot is not positive names the culprit.
    for k in 1..=n {
        let mut sub: Vec<f64> = (0..k * k).map(|i| m[(i / k) * n + i % k]).collect();
        let mut rhs = vec![0.0; k];
        if !cholesky_solve(&mut sub, &mut rhs) {
            return Err(Error::invalid(
                "urdf.joint",
                format!(
                    "joint `{}` moves no mass or inertia about its axis (the links it carries lack <inertial>?)",
                    model.joint_names[k - 1]
                ),
            ));
        }
    }
    Ok(())
}
