//! Offline position inverse kinematics by damped least squares, and Cartesian tool paths (a
//! circle, a polyline) turned into joint paths.

use std::f64::consts::TAU;

use super::spatial::{cross, dot, scale, sub, Vec3};
use super::{FrameId, Multibody};
use crate::error::{check_finite, check_len, check_positive, Error, Result};
use crate::path::{Boundary, PiecewisePath};
use crate::robot::{cholesky_solve, Dynamics};

/// Largest joint change between neighbouring samples of a Cartesian path [rad or m]: more means
/// the solution switched branches or passed near a singularity, and the spline would swing.
const MAX_JUMP: f64 = 0.5;

/// Settings of [`inverse_kinematics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Distance to the target that counts as reached [m] (> 0).
    pub tolerance: f64,
    /// Most iterations per target.
    pub max_iterations: usize,
    /// Damping `λ` of the step `Δq = Jᵀ(J·Jᵀ + λ²·1)⁻¹·e` [m] (> 0): keeps steps bounded near
    /// singular configurations.
    pub damping: f64,
    /// Largest change of any joint in one iteration [rad or m] (> 0).
    pub max_step: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self { tolerance: 1e-10, max_iterations: 500, damping: 1e-3, max_step: 0.2 }
    }
}

impl IkOptions {
    fn validate(&self) -> Result<()> {
        check_positive("ik.tolerance", self.tolerance)?;
        check_positive("ik.damping", self.damping)?;
        check_positive("ik.max_step", self.max_step)?;
        if self.max_iterations == 0 {
            return Err(Error::invalid("ik.max_iterations", "must be ≥ 1"));
        }
        Ok(())
    }
}

/// Why a target was not reached.
enum Failure {
    /// The nearest point found is this far from the target [m].
    OutOfReach(f64),
    /// Reached only with joint `k` at `value`, outside its limits.
    OutsideLimits { joint: usize, value: f64 },
}

impl Failure {
    fn describe(&self, model: &Multibody) -> String {
        match *self {
            Failure::OutOfReach(distance) => format!("out of reach (distance {distance:.3e} m)"),
            Failure::OutsideLimits { joint, value } => {
                let (lower, upper) = model.position_limits();
                format!(
                    "reachable only outside the joint limits (joint `{}` at {value:.4}, limits [{}, {}])",
                    model.joint_names()[joint],
                    lower[joint],
                    upper[joint]
                )
            }
        }
    }
}

/// Joint positions (`len = dof`) that put the point at `offset` [m] in `frame` at `target` [m],
/// by damped least squares from `q_seed`, within the joint limits. Fails naming `target` when
/// the point is out of reach (with the remaining distance) or reachable only outside the limits.
pub fn inverse_kinematics(
    model: &Multibody,
    frame: FrameId,
    offset: [f64; 3],
    target: [f64; 3],
    q_seed: &[f64],
    options: &IkOptions,
) -> Result<Vec<f64>> {
    options.validate()?;
    check_finite("offset", &offset)?;
    check_finite("target", &target)?;
    check_len("q_seed", model.dof(), q_seed.len())?;
    check_finite("q_seed", q_seed)?;
    solve(model, frame, offset, target, q_seed, options).map_err(|f| Error::invalid("target", f.describe(model)))
}

/// Within the limits first; if that stalls, without them (a different local solution may lie
/// within the limits after all, else it tells a limit problem from an unreachable target).
fn solve(
    model: &Multibody,
    frame: FrameId,
    offset: Vec3,
    target: Vec3,
    seed: &[f64],
    options: &IkOptions,
) -> std::result::Result<Vec<f64>, Failure> {
    let (lower, upper) = model.position_limits();
    let mut q: Vec<f64> = seed.iter().zip(lower.iter().zip(upper)).map(|(v, (l, u))| v.clamp(*l, *u)).collect();
    if descend(model, frame, offset, target, &mut q, options, true) <= options.tolerance {
        return Ok(q);
    }
    let mut free = seed.to_vec();
    let distance = descend(model, frame, offset, target, &mut free, options, false);
    if distance > options.tolerance {
        return Err(Failure::OutOfReach(distance));
    }
    let outside = |k: usize| (lower[k] - free[k]).max(free[k] - upper[k]);
    match (0..free.len()).filter(|&k| outside(k) > 0.0).max_by(|&a, &b| outside(a).total_cmp(&outside(b))) {
        Some(joint) => Err(Failure::OutsideLimits { joint, value: free[joint] }),
        None => Ok(free),
    }
}

/// Damped least-squares iterations on `q` (clamped into the limits after each step when
/// `limited`); returns the final distance to the target [m].
fn descend(
    model: &Multibody,
    frame: FrameId,
    offset: Vec3,
    target: Vec3,
    q: &mut [f64],
    options: &IkOptions,
    limited: bool,
) -> f64 {
    let n = model.dof();
    let (lower, upper) = model.position_limits();
    let mut jac = vec![0.0; 3 * n];
    let mut p = [0.0; 3];
    for _ in 0..options.max_iterations {
        model.point_kinematics(q, frame, offset, &mut p, Some(&mut jac));
        let e = sub(target, p);
        if dot(e, e).sqrt() <= options.tolerance {
            break;
        }
        // y = (J·Jᵀ + λ²·1)⁻¹·e, then Δq = Jᵀ·y.
        let mut a = [0.0; 9];
        for r in 0..3 {
            for c in 0..3 {
                a[r * 3 + c] = (0..n).map(|k| jac[r * n + k] * jac[c * n + k]).sum::<f64>();
            }
            a[r * 3 + r] += options.damping * options.damping;
        }
        let mut y = e;
        if !cholesky_solve(&mut a, &mut y) {
            break;
        }
        let step: Vec<f64> = (0..n).map(|k| (0..3).map(|r| jac[r * n + k] * y[r]).sum()).collect();
        let largest = step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
        let shrink = if largest > options.max_step { options.max_step / largest } else { 1.0 };
        for k in 0..n {
            q[k] += shrink * step[k];
            if limited {
                q[k] = q[k].clamp(lower[k], upper[k]);
            }
        }
    }
    model.point_kinematics(q, frame, offset, &mut p, None);
    let e = sub(target, p);
    dot(e, e).sqrt()
}

/// A sampled Cartesian path of the tool: `points[i]` [m] at `times[i]` [s].
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianSamples {
    /// Sample times [s], from 0, increasing.
    pub times: Vec<f64>,
    /// Tool positions [m].
    pub points: Vec<[f64; 3]>,
}

/// The minimum-jerk profile `σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵` on `τ ∈ [0, 1]` (rest to rest).
fn min_jerk(tau: f64) -> f64 {
    tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
}

/// Most samples of a Cartesian path (inverse kinematics runs at each; a mistyped size must be an
/// error, not an allocation that aborts the process).
pub const MAX_CARTESIAN_SAMPLES: usize = 1_000_000;

/// One revolution of a circle of `radius` [m] about `center` [m] in the plane normal to
/// `normal`, counter-clockwise about it, with a minimum-jerk angle over `duration` [s] (rest to
/// rest), sampled at `samples` (≥ 3) uniform times. It starts on the world x axis projected into
/// the plane (the y axis if the normal is along x).
pub fn circle(
    center: [f64; 3],
    radius: f64,
    normal: [f64; 3],
    duration: f64,
    samples: usize,
) -> Result<CartesianSamples> {
    check_finite("circle.center", &center)?;
    check_positive("circle.radius", radius)?;
    check_positive("circle.duration", duration)?;
    check_finite("circle.normal", &normal)?;
    let norm = dot(normal, normal).sqrt();
    if !(norm > 0.0) {
        return Err(Error::invalid("circle.normal", "must be a non-zero vector"));
    }
    if samples < 3 {
        return Err(Error::TooFewPoints { field: "circle.samples", min: 3, got: samples });
    }
    if samples > MAX_CARTESIAN_SAMPLES {
        return Err(Error::invalid("circle.samples", format!("must be at most {MAX_CARTESIAN_SAMPLES}, got {samples}")));
    }
    let n = scale(1.0 / norm, normal);
    let seed = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let u = sub(seed, scale(dot(seed, n), n));
    let u = scale(1.0 / dot(u, u).sqrt(), u);
    let v = cross(n, u);
    let times: Vec<f64> = (0..samples).map(|i| duration * i as f64 / (samples - 1) as f64).collect();
    let points = times
        .iter()
        .map(|t| {
            let (s, c) = (TAU * min_jerk(t / duration)).sin_cos();
            [0, 1, 2].map(|k| center[k] + radius * (c * u[k] + s * v[k]))
        })
        .collect();
    Ok(CartesianSamples { times, points })
}

/// Straight segments through `vertices` [m], resting at each: every segment takes a share of
/// `duration` [s] proportional to its length, follows a minimum-jerk profile and is sampled at
/// `samples_per_segment` (≥ 2) intervals.
pub fn polyline(vertices: &[[f64; 3]], duration: f64, samples_per_segment: usize) -> Result<CartesianSamples> {
    if vertices.len() < 2 {
        return Err(Error::TooFewPoints { field: "polyline.vertices", min: 2, got: vertices.len() });
    }
    check_finite("polyline.vertices", vertices.as_flattened())?;
    check_positive("polyline.duration", duration)?;
    if samples_per_segment < 2 {
        return Err(Error::TooFewPoints { field: "polyline.samples_per_segment", min: 2, got: samples_per_segment });
    }
    let total = samples_per_segment.saturating_mul(vertices.len() - 1);
    if total > MAX_CARTESIAN_SAMPLES {
        return Err(Error::invalid(
            "polyline.samples_per_segment",
            format!("{total} samples in all, at most {MAX_CARTESIAN_SAMPLES}"),
        ));
    }
    let lengths: Vec<f64> = vertices.windows(2).map(|w| dot(sub(w[1], w[0]), sub(w[1], w[0])).sqrt()).collect();
    let total: f64 = lengths.iter().sum();
    if let Some(k) = lengths.iter().position(|l| !(*l > 0.0)) {
        return Err(Error::invalid("polyline.vertices", format!("vertices {k} and {} coincide", k + 1)));
    }
    let (mut times, mut points) = (vec![0.0], vec![vertices[0]]);
    let mut start = 0.0;
    for (w, length) in vertices.windows(2).zip(&lengths) {
        let span = duration * length / total;
        for i in 1..=samples_per_segment {
            let tau = i as f64 / samples_per_segment as f64;
            let sigma = min_jerk(tau);
            times.push(start + span * tau);
            points.push([0, 1, 2].map(|k| w[0][k] + sigma * (w[1][k] - w[0][k])));
        }
        start += span;
    }
    Ok(CartesianSamples { times, points })
}

/// The joint path that moves the point at `offset` [m] in `frame` through `points` [m] at
/// `times` [s]: inverse kinematics at every point from the previous solution (the first from
/// `q_seed`), joined by a C² cubic spline at rest at both ends. Sample densely (the spline
/// interpolates in joint space). Fails naming `path.points` and the index of a point out of
/// reach, reachable only outside the joint limits, or where a joint jumps by more than 0.5 rad
/// (or m) from the previous point.
pub fn cartesian_path(
    model: &Multibody,
    frame: FrameId,
    offset: [f64; 3],
    points: &[[f64; 3]],
    times: &[f64],
    q_seed: &[f64],
) -> Result<PiecewisePath> {
    let options = IkOptions::default();
    check_finite("offset", &offset)?;
    check_len("path.times", points.len(), times.len())?;
    check_finite("path.points", points.as_flattened())?;
    check_len("q_seed", model.dof(), q_seed.len())?;
    check_finite("q_seed", q_seed)?;
    let mut q = q_seed.to_vec();
    let mut rows = Vec::with_capacity(points.len() * q.len());
    for (i, point) in points.iter().enumerate() {
        let next = solve(model, frame, offset, *point, &q, &options)
            .map_err(|f| Error::invalid("path.points", format!("point {i} {point:?}: {}", f.describe(model))))?;
        if let Some(k) = (0..q.len()).find(|&k| i > 0 && (next[k] - q[k]).abs() > MAX_JUMP) {
            return Err(Error::invalid(
                "path.points",
                format!(
                    "point {i} {point:?}: joint `{}` jumps {:.3} from point {} (near a singularity? sample more densely)",
                    model.joint_names()[k],
                    next[k] - q[k],
                    i - 1
                ),
            ));
        }
        q = next;
        rows.extend_from_slice(&q);
    }
    PiecewisePath::spline(times, &rows, model.dof(), Boundary::Clamped)
}
