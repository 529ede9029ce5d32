//! URDF → [`Multibody`]: checks the kinematic tree, merges links on fixed joints into their
//! parent body (keeping them as named frames) and numbers the moving joints as Pinocchio does.
//!
//! Pinocchio reads URDF through urdfdom, which keeps a link's child joints in a map keyed by
//! name; its depth-first walk therefore visits the children of each link sorted by joint name.

use std::collections::{HashMap, HashSet};

use urdf_rs::{Joint, JointType, Link, Robot};

use super::spatial::{rotate_tensor, rpy_rotation, scale, Inertia, Mat3, Pose, Vec3};
use super::{Body, Frame, JointKind, Multibody};
use crate::error::{Error, Result};
use crate::robot::{cholesky_solve, Dynamics, MAX_DOF, MAX_INERTIA, MAX_LENGTH, MAX_MASS};

/// Parses a URDF document (no file I/O: the caller reads the file).
pub(super) fn parse(xml: &str) -> Result<Multibody> {
    super::xml_limits::check(xml)?;
    let robot = urdf_rs::read_from_string(xml).map_err(|e| {
        // urdf-rs does not say where a number is bad; the streaming pass finds it.
        let reason = super::xml_limits::bad_number(xml).unwrap_or_else(|| e.to_string().chars().take(300).collect());
        Error::invalid("urdf", format!("not a valid URDF: {reason}"))
    })?;
    let tree = Tree::new(&robot)?;
    let model = tree.build(robot.name.clone())?;
    check_massless_bodies(&model)?;
    check_mass_matrix(&model)?;
    Ok(model)
}

/// The links and, for each, its child joints sorted by name.
struct Tree<'a> {
    links: HashMap<&'a str, &'a Link>,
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
        let mut parent_of: HashMap<&str, &str> = HashMap::new();
        let mut children: HashMap<&str, Vec<&Joint>> = HashMap::new();
        let mut joint_names = HashSet::new();
        for joint in &robot.joints {
            let name = joint.name.as_str();
            if !joint_names.insert(name) {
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
            if let Some(first) = parent_of.insert(child, name) {
                return Err(Error::invalid(
                    "urdf.link",
                    format!("link `{child}` has two parent joints, `{first}` and `{name}` (a closed loop)"),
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
        let tree = Tree { links, children, root };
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

    /// Walks the tree depth first (children by joint name), numbering the moving joints and
    /// merging each link into the body of the nearest moving joint above it (or the world).
    fn build(&self, name: String) -> Result<Multibody> {
        let mut model = Multibody {
            name,
            bodies: Vec::new(),
            joint_names: Vec::new(),
            frames: Vec::new(),
            frame_names: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
            velocity: Vec::new(),
            effort: Vec::new(),
        };
        // (link, the moving joint above it if any, slot of the body above (0 = world, k + 1 = body
        // k), the link's or joint's placement in that body). Bodies are numbered when popped, so
        // in depth-first preorder; an explicit stack, so that a long chain cannot overflow.
        let mut stack: Vec<(&str, Option<&Joint>, usize, Pose)> = vec![(self.root, None, 0, Pose::IDENTITY)];
        while let Some((name, joint, above, placement)) = stack.pop() {
            let (slot, placement) = match joint {
                Some(joint) => {
                    model.bodies.push(moving_body(joint, above, placement)?);
                    let (lower, upper, velocity, effort) = limits(joint)?;
                    model.lower.push(lower);
                    model.upper.push(upper);
                    model.velocity.push(velocity);
                    model.effort.push(effort);
                    model.joint_names.push(joint.name.clone());
                    (model.bodies.len(), Pose::IDENTITY)
                }
                None => (above, placement),
            };
            model.frames.push(Frame { slot, placement });
            model.frame_names.push(name.to_owned());
            // Every link's inertial is checked; those fixed to the world move with no joint.
            let inertia = link_inertia(self.links[name])?;
            if slot > 0 {
                let body = &mut model.bodies[slot - 1];
                body.inertia = body.inertia.add(&inertia.expressed_out(&placement));
            }
            // Pushed in reverse so that the children are popped in name order.
            for joint in self.children.get(name).into_iter().flatten().rev() {
                let origin = placement.compose(&pose(&joint.origin.xyz, &joint.origin.rpy, "urdf.joint", &joint.name)?);
                let moving = (joint.joint_type != JointType::Fixed).then_some(*joint);
                stack.push((joint.child.link.as_str(), moving, slot, origin));
            }
        }
        let n = model.bodies.len();
        if n > MAX_DOF {
            return Err(Error::invalid("urdf.joint", format!("{n} moving joints, at most {MAX_DOF} supported")));
        }
        Ok(model)
    }
}

/// Only revolute, continuous, prismatic and fixed joints, without `<mimic>`.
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
    if let Some(mimic) = &joint.mimic {
        return Err(Error::invalid(
            "urdf.joint",
            format!("joint `{name}` mimics `{}`; mimic joints are not supported", mimic.joint),
        ));
    }
    Ok(())
}

/// The body moved by a revolute, continuous or prismatic `joint` placed at `origin` in the body
/// in `parent` (slot), with its unit axis; the inertia is added as the links are merged.
fn moving_body(joint: &Joint, parent: usize, origin: Pose) -> Result<Body> {
    let kind = if joint.joint_type == JointType::Prismatic { JointKind::Prismatic } else { JointKind::Revolute };
    let axis = *joint.axis.xyz;
    let norm = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(Error::invalid("urdf.joint", format!("joint `{}` has axis {axis:?}, not a direction", joint.name)));
    }
    Ok(Body { parent, kind, axis: scale(1.0 / norm, axis), placement: origin, inertia: Inertia::ZERO })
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
/// semi-definite (up to rounding). A link without `<inertial>` has zero inertia.
fn link_inertia(link: &Link) -> Result<Inertia> {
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
            format!("link `{name}`: mass {mass:e} kg or an inertia entry beyond {MAX_MASS:e} kg, {MAX_INERTIA:e} kg·m²"),
        ));
    }
    if !positive_semidefinite(&ic) {
        return Err(Error::invalid(
            "urdf.link",
            format!("link `{name}`: inertia {ic:?} is not positive semi-definite"),
        ));
    }
    let frame = pose(&inertial.origin.xyz, &inertial.origin.rpy, "urdf.link", name)?;
    // The inertia is given about the centre of mass, in the axes of `<inertial><origin>`.
    Ok(Inertia::new(mass, frame.pos, &rotate_tensor(&frame.rot, &ic)))
}

/// All principal minors ≥ 0, up to rounding relative to the trace.
fn positive_semidefinite(m: &Mat3) -> bool {
    let s = m[0][0].abs() + m[1][1].abs() + m[2][2].abs();
    let eps = 1e-12;
    let minor = |a: usize, b: usize| m[a][a] * m[b][b] - m[a][b] * m[a][b];
    let det = m[0][0] * minor(1, 2) - m[0][1] * (m[0][1] * m[2][2] - m[1][2] * m[0][2])
        + m[0][2] * (m[0][1] * m[1][2] - m[1][1] * m[0][2]);
    (0..3).all(|k| m[k][k] >= -eps * s)
        && [minor(0, 1), minor(0, 2), minor(1, 2)].iter().all(|d| *d >= -eps * s * s)
        && det >= -eps * s * s * s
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
                    model.joint_names[k], carried[k]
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
