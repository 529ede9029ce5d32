//! Offline inverse kinematics of a point or a pose by damped least squares, and Cartesian tool
//! paths (a circle, a polyline, sampled poses) turned into joint paths.

use std::f64::consts::TAU;

use super::pose::{orientation_error, quaternion_from_rotation, rotation_from_quaternion, slerp};
use super::spatial::{axis_rotation, cross, dot, mat_mul, scale, sub, Mat3, Vec3};
use super::{FrameId, Multibody};
use crate::error::{check_finite, check_len, check_positive, Error, Result};
use crate::path::{Boundary, PiecewisePath};
use crate::robot::{cholesky_factor, cholesky_substitute, dot_n, Dynamics};

/// Largest joint change between neighbouring samples of a Cartesian path [rad or m]: more means
/// the solution switched branches or passed near a singularity, and the spline would swing.
const MAX_JUMP: f64 = 0.5;

/// Settings of [`inverse_kinematics`] and [`pose_inverse_kinematics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Distance to the target that counts as reached [m] (> 0).
    pub tolerance: f64,
    /// Angle to the target orientation that counts as reached [rad] (> 0; pose targets).
    pub angle_tolerance: f64,
    /// Most iterations per target.
    pub max_iterations: usize,
    /// Damping `λ` of the step `Δq = Jᵀ(J·Jᵀ + λ²·1)⁻¹·e` [m] (> 0): keeps steps bounded near
    /// singular configurations.
    pub damping: f64,
    /// Largest change of any joint in one iteration [rad or m] (> 0).
    pub max_step: f64,
    /// The length [m] an orientation error of 1 rad weighs as against a position error in the
    /// pose problem (> 0): the angular rows of `J` and `e` are multiplied by it.
    pub orientation_weight: f64,
    /// Fraction [1] in `[0, 1]` of the way to the seed taken per iteration in the null space of a
    /// redundant arm's pose Jacobian (0: no pull; the seed's posture is kept along a path).
    pub null_space_gain: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            angle_tolerance: 1e-10,
            max_iterations: 500,
            damping: 1e-3,
            max_step: 0.2,
            orientation_weight: 0.2,
            null_space_gain: 0.5,
        }
    }
}

impl IkOptions {
    fn validate(&self) -> Result<()> {
        check_positive("ik.tolerance", self.tolerance)?;
        check_positive("ik.angle_tolerance", self.angle_tolerance)?;
        check_positive("ik.damping", self.damping)?;
        check_positive("ik.max_step", self.max_step)?;
        check_positive("ik.orientation_weight", self.orientation_weight)?;
        if !(0.0..=1.0).contains(&self.null_space_gain) {
            return Err(Error::invalid(
                "ik.null_space_gain",
                format!("must be in [0, 1], got {}", self.null_space_gain),
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::invalid("ik.max_iterations", "must be ≥ 1"));
        }
        Ok(())
    }
}

/// Smallest singular value [m per joint unit] of the (orientation-weighted) task Jacobian at a
/// solution: below it the configuration is singular and a path through it would swing.
const SINGULAR: f64 = 1e-5;

/// What the inverse kinematics aims at: the tool point [m] and, for a pose, the frame's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Goal {
    position: Vec3,
    rotation: Option<Mat3>,
}

/// Why a target was not reached.
enum Failure {
    /// The nearest pose found is this far from the target [m] and [rad].
    OutOfReach(f64, f64),
    /// Reached only with joint `k` at `value`, outside its limits.
    OutsideLimits { joint: usize, value: f64 },
    /// Reached only at a singular configuration (smallest singular value of the task Jacobian).
    Singular(f64),
}

impl Failure {
    fn describe(&self, model: &Multibody) -> String {
        match *self {
            Failure::OutOfReach(distance, angle) if angle > 0.0 => {
                format!("out of reach (distance {distance:.3e} m, angle {angle:.3e} rad)")
            }
            Failure::OutOfReach(distance, _) => format!("out of reach (distance {distance:.3e} m)"),
            Failure::OutsideLimits { joint, value } => {
                let (lower, upper) = model.position_limits();
                format!(
                    "reachable only outside the joint limits (joint `{}` at {value:.4}, limits [{}, {}])",
                    model.joint_names()[joint],
                    lower[joint],
                    upper[joint]
                )
            }
            Failure::Singular(sigma) => format!(
                "reachable only at a singular configuration (smallest singular value {sigma:.1e} of the Jacobian)"
            ),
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
    check_finite("target", &target)?;
    let goal = Goal { position: target, rotation: None };
    checked_solve(model, frame, offset, goal, q_seed, options)
}

/// Joint positions (`len = dof`) that put the point at `offset` [m] in `frame` at `position` [m]
/// with the frame's axes at `rotation` (row-major, columns the frame's axes in the world), by
/// damped least squares on the 6-D error `(Δp, w·Δθ)` from `q_seed`, within the joint limits; a
/// redundant arm is pulled toward `q_seed` in the Jacobian's null space. Fails naming `target`
/// when the pose is out of reach, reachable only outside the limits or only at a singularity.
pub fn pose_inverse_kinematics(
    model: &Multibody,
    frame: FrameId,
    offset: [f64; 3],
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    q_seed: &[f64],
    options: &IkOptions,
) -> Result<Vec<f64>> {
    check_finite("target", &position)?;
    check_finite("target", rotation.as_flattened())?;
    let goal = Goal { position, rotation: Some(rotation) };
    checked_solve(model, frame, offset, goal, q_seed, options)
}

fn checked_solve(
    model: &Multibody,
    frame: FrameId,
    offset: [f64; 3],
    goal: Goal,
    q_seed: &[f64],
    options: &IkOptions,
) -> Result<Vec<f64>> {
    options.validate()?;
    check_finite("offset", &offset)?;
    check_len("q_seed", model.dof(), q_seed.len())?;
    check_finite("q_seed", q_seed)?;
    let mut ik = Ik::new(model, frame, offset, options, q_seed);
    ik.solve(goal, q_seed).map_err(|f| Error::invalid("target", f.describe(model)))
}

/// Most rows of a task (a pose): the size of the small dense systems, kept on the stack.
const TASK: usize = 6;

/// A square matrix of at most [`TASK`] rows, an `m × m` one row-major in its first `m²` entries.
type Small = [f64; TASK * TASK];

/// The null-space pull has settled once no joint moves by more than this in an iteration [rad or
/// m]: the posture is then the pull's fixed point to rounding (at the default gain each step
/// halves what is left, so what is left is about one step).
const SETTLED: f64 = 1e-12;

/// One inverse-kinematics problem: the tool, the settings, the posture a redundant arm is pulled
/// toward, and the buffers of the iterations (sized once: an iteration allocates nothing).
struct Ik<'a> {
    model: &'a Multibody,
    frame: FrameId,
    offset: Vec3,
    options: &'a IkOptions,
    rest: &'a [f64],
    /// The weighted task Jacobian (`6 × dof`, row-major).
    jac: Vec<f64>,
    /// An iteration's joint step and its pull toward the seed (`len = dof` each).
    step: Vec<f64>,
    pull: Vec<f64>,
}

/// The remaining position [m] and orientation [rad] errors.
#[derive(Debug, Clone, Copy)]
struct Residual {
    distance: f64,
    angle: f64,
}

impl<'a> Ik<'a> {
    fn new(model: &'a Multibody, frame: FrameId, offset: Vec3, options: &'a IkOptions, rest: &'a [f64]) -> Self {
        let n = model.dof();
        Self { model, frame, offset, options, rest, jac: vec![0.0; 6 * n], step: vec![0.0; n], pull: vec![0.0; n] }
    }

    /// Within the limits first; if that stalls, without them (a different local solution may lie
    /// within the limits after all, else it tells a limit problem from an unreachable target).
    fn solve(&mut self, goal: Goal, start: &[f64]) -> std::result::Result<Vec<f64>, Failure> {
        let (lower, upper) = self.model.position_limits();
        let mut q: Vec<f64> = start.iter().zip(lower.iter().zip(upper)).map(|(v, (l, u))| v.clamp(*l, *u)).collect();
        let within = self.descend(goal, &mut q, true);
        if self.reached(within) {
            return self.regular(goal, q);
        }
        let mut free = start.to_vec();
        let left = self.descend(goal, &mut free, false);
        if !self.reached(left) {
            return Err(Failure::OutOfReach(left.distance, left.angle));
        }
        let outside = |k: usize| (lower[k] - free[k]).max(free[k] - upper[k]);
        match (0..free.len()).filter(|&k| outside(k) > 0.0).max_by(|&a, &b| outside(a).total_cmp(&outside(b))) {
            Some(joint) => Err(Failure::OutsideLimits { joint, value: free[joint] }),
            None => self.regular(goal, free),
        }
    }

    fn reached(&self, r: Residual) -> bool {
        r.distance <= self.options.tolerance && r.angle <= self.options.angle_tolerance
    }

    /// `q` if the task Jacobian there has full rank (smallest singular value ≥ [`SINGULAR`]).
    fn regular(&mut self, goal: Goal, q: Vec<f64>) -> std::result::Result<Vec<f64>, Failure> {
        let (m, n) = (rows(goal), q.len());
        self.error(goal, &q);
        let (a, size) = normal_matrix(&self.jac, m, n);
        if definite_below(&a, size, SINGULAR) {
            return Ok(q);
        }
        Err(Failure::Singular(smallest_singular_value(&a, size)))
    }

    /// The error `e = (Δp, w·Δθ)` (first `rows(goal)` entries) at `q`, the weighted task
    /// Jacobian into `self.jac` (`6 × dof`, its first `rows(goal)` rows used) and the residual.
    fn error(&mut self, goal: Goal, q: &[f64]) -> ([f64; TASK], Residual) {
        let pose = self.model.pose_kinematics(q, self.frame, self.offset, Some(&mut self.jac));
        let dp = sub(goal.position, pose.position);
        let mut e = [dp[0], dp[1], dp[2], 0.0, 0.0, 0.0];
        let mut angle = 0.0;
        if let Some(target) = goal.rotation {
            let w = self.options.orientation_weight;
            let dr = orientation_error(&target, &pose.rotation);
            angle = dot(dr, dr).sqrt();
            e[3..].copy_from_slice(&scale(w, dr));
            self.jac[3 * q.len()..].iter_mut().for_each(|v| *v *= w);
        }
        (e, Residual { distance: dot(dp, dp).sqrt(), angle })
    }

    /// Damped least-squares iterations on `q` (clamped into the limits after each step when
    /// `limited`); returns the final residual. For a pose on a redundant arm, the first phase
    /// also moves toward the seed in the null space until that settles, the second only
    /// refines the pose.
    fn descend(&mut self, goal: Goal, q: &mut [f64], limited: bool) -> Residual {
        let (n, m) = (self.model.dof(), rows(goal));
        let (lower, upper) = self.model.position_limits();
        let lambda2 = self.options.damping * self.options.damping;
        let gain = self.options.null_space_gain;
        let mut pull = goal.rotation.is_some() && n > m && gain > 0.0;
        for iteration in 0..self.options.max_iterations {
            let (mut y, residual) = self.error(goal, q);
            if !pull && self.reached(residual) {
                break;
            }
            // y = (J·Jᵀ + λ²·1)⁻¹·e, then Δq = Jᵀ·y.
            let mut factor = gram(&self.jac, m, n, lambda2);
            if !cholesky_factor(&mut factor[..m * m], m) {
                break;
            }
            cholesky_substitute(&factor[..m * m], &mut y[..m]);
            self.step.fill(0.0);
            add_transpose_times(&self.jac, m, n, &y, 1.0, &mut self.step);
            if pull {
                // z − Jᵀ(J·Jᵀ + λ²)⁻¹·J·z, z = gain·(seed − q): the pull toward the seed, without
                // moving the tool.
                for ((p, r), v) in self.pull.iter_mut().zip(self.rest).zip(q.iter()) {
                    *p = gain * (r - *v);
                }
                let mut jz = times(&self.jac, m, n, &self.pull);
                cholesky_substitute(&factor[..m * m], &mut jz[..m]);
                add_transpose_times(&self.jac, m, n, &jz, -1.0, &mut self.pull);
                let (mut null, mut whole) = (0.0f64, 0.0f64);
                for (s, v) in self.step.iter_mut().zip(&self.pull) {
                    *s += v;
                    null = null.max(v.abs());
                    whole = whole.max(s.abs());
                }
                // Settled when the pull itself vanishes (the seed's posture already) or when the
                // whole step does (its fixed point, where the pull and the damping balance).
                let settled = null < 1e-12 || whole < SETTLED;
                pull = !(settled || 2 * iteration >= self.options.max_iterations);
            }
            let largest = self.step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
            let shrink = if largest > self.options.max_step { self.options.max_step / largest } else { 1.0 };
            for k in 0..n {
                q[k] += shrink * self.step[k];
                if limited {
                    q[k] = q[k].clamp(lower[k], upper[k]);
                }
            }
        }
        self.error(goal, q).1
    }
}

/// Rows of the task: 3 for a point, 6 for a pose.
fn rows(goal: Goal) -> usize {
    if goal.rotation.is_some() {
        6
    } else {
        3
    }
}

/// `J·Jᵀ + shift·1` (`m × m`, `m ≤ 6`) of the first `m` rows of `jac` (`n` wide).
fn gram(jac: &[f64], m: usize, n: usize, shift: f64) -> Small {
    let mut a = [0.0; TASK * TASK];
    for (r, row) in jac.chunks_exact(n).take(m).enumerate() {
        for (c, other) in jac.chunks_exact(n).take(r + 1).enumerate() {
            let v = dot_n(row, other);
            a[r * m + c] = v;
            a[c * m + r] = v;
        }
        a[r * m + r] += shift;
    }
    a
}

/// `J·v` for the first `m` rows of `jac` (`n` wide, `len(v) = n`).
fn times(jac: &[f64], m: usize, n: usize, v: &[f64]) -> [f64; TASK] {
    let mut out = [0.0; TASK];
    for (o, row) in out.iter_mut().zip(jac.chunks_exact(n).take(m)) {
        *o = dot_n(row, v);
    }
    out
}

/// `Jᵀ·y` for the first `m` rows of `jac` (`n` wide), added to `out` (`len = n`) times `sign`.
fn add_transpose_times(jac: &[f64], m: usize, n: usize, y: &[f64; TASK], sign: f64, out: &mut [f64]) {
    for (row, y) in jac.chunks_exact(n).take(m).zip(y) {
        for (o, j) in out.iter_mut().zip(row) {
            *o += sign * j * y;
        }
    }
}

/// `J·Jᵀ` (`m × m`) or, for fewer joints than rows, `Jᵀ·J` (`n × n`): the normal matrix whose
/// smallest eigenvalue is `σ_min(J)²`, and its size (≤ 6).
fn normal_matrix(jac: &[f64], m: usize, n: usize) -> (Small, usize) {
    if m <= n {
        return (gram(jac, m, n, 0.0), m);
    }
    let mut a = [0.0; TASK * TASK];
    for r in 0..n {
        for c in 0..n {
            a[r * n + c] = (0..m).map(|k| jac[k * n + r] * jac[k * n + c]).sum::<f64>();
        }
    }
    (a, n)
}

/// Whether the normal matrix `a` (`size × size`) has all its eigenvalues above `sigma²`, i.e.
/// `a − σ²·1` has a Cholesky factor.
fn definite_below(a: &Small, size: usize, sigma: f64) -> bool {
    let mut shifted = *a;
    (0..size).for_each(|r| shifted[r * size + r] -= sigma * sigma);
    cholesky_factor(&mut shifted[..size * size], size)
}

/// The smallest singular value from the normal matrix `a` (`size × size`): the largest `σ` for
/// which `a − σ²·1` still has a Cholesky factor, by bisection (for the error message).
fn smallest_singular_value(a: &Small, size: usize) -> f64 {
    let (mut lo, mut hi) = (0.0f64, SINGULAR);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if definite_below(a, size, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// A sampled Cartesian path of the tool: `points[i]` [m] at `times[i]` [s], and optionally the
/// tool frame's orientation there.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianSamples {
    /// Sample times [s], from 0, increasing.
    pub times: Vec<f64>,
    /// Tool positions [m].
    pub points: Vec<[f64; 3]>,
    /// Tool frame orientations as unit quaternions `[x, y, z, w]` (one per sample), or `None`:
    /// the position alone is prescribed and the orientation follows from the inverse kinematics.
    pub orientations: Option<Vec<[f64; 4]>>,
}

impl CartesianSamples {
    /// The same samples with the orientation fixed at the quaternion `[x, y, z, w]` throughout.
    pub fn with_orientation(mut self, quaternion: [f64; 4]) -> Result<Self> {
        let unit = quaternion_from_rotation(&rotation_from_quaternion("orientation", quaternion)?);
        self.orientations = Some(vec![unit; self.points.len()]);
        Ok(self)
    }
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
    circle_with(center, radius, normal, duration, samples, None)
}

/// The [`circle`] with the tool turning with it: its orientation starts at the quaternion
/// `start` `[x, y, z, w]` and turns about the circle's normal by the circle's angle, on the same
/// minimum-jerk timing law (the tool keeps its attitude to the path, as a nozzle or a knife).
pub fn circle_turning(
    center: [f64; 3],
    radius: f64,
    normal: [f64; 3],
    duration: f64,
    samples: usize,
    start: [f64; 4],
) -> Result<CartesianSamples> {
    let start = rotation_from_quaternion("circle.orientation", start)?;
    circle_with(center, radius, normal, duration, samples, Some(start))
}

fn circle_with(
    center: [f64; 3],
    radius: f64,
    normal: [f64; 3],
    duration: f64,
    samples: usize,
    turning: Option<Mat3>,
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
        return Err(Error::invalid(
            "circle.samples",
            format!("must be at most {MAX_CARTESIAN_SAMPLES}, got {samples}"),
        ));
    }
    let n = scale(1.0 / norm, normal);
    let seed = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let u = sub(seed, scale(dot(seed, n), n));
    let u = scale(1.0 / dot(u, u).sqrt(), u);
    let v = cross(n, u);
    let times: Vec<f64> = (0..samples).map(|i| duration * i as f64 / (samples - 1) as f64).collect();
    let angles: Vec<f64> = times.iter().map(|t| TAU * min_jerk(t / duration)).collect();
    let points = angles
        .iter()
        .map(|angle| {
            let (s, c) = angle.sin_cos();
            [0, 1, 2].map(|k| center[k] + radius * (c * u[k] + s * v[k]))
        })
        .collect();
    let orientations = turning.map(|start| {
        angles.iter().map(|angle| quaternion_from_rotation(&mat_mul(&axis_rotation(n, *angle), &start))).collect()
    });
    Ok(CartesianSamples { times, points, orientations })
}

/// Straight segments through `vertices` [m], resting at each: every segment takes a share of
/// `duration` [s] proportional to its length, follows a minimum-jerk profile and is sampled at
/// `samples_per_segment` (≥ 2) intervals.
pub fn polyline(vertices: &[[f64; 3]], duration: f64, samples_per_segment: usize) -> Result<CartesianSamples> {
    polyline_with(vertices, None, duration, samples_per_segment)
}

/// The [`polyline`] with an orientation per vertex (quaternions `[x, y, z, w]`, one per vertex):
/// along each segment the rotation goes by slerp from one vertex's to the next on the same
/// minimum-jerk timing law as the position, so both rest at every vertex.
pub fn polyline_poses(
    vertices: &[[f64; 3]],
    orientations: &[[f64; 4]],
    duration: f64,
    samples_per_segment: usize,
) -> Result<CartesianSamples> {
    check_len("polyline.orientations", vertices.len(), orientations.len())?;
    let mut units = Vec::with_capacity(orientations.len());
    for q in orientations {
        units.push(quaternion_from_rotation(&rotation_from_quaternion("polyline.orientations", *q)?));
    }
    polyline_with(vertices, Some(&units), duration, samples_per_segment)
}

fn polyline_with(
    vertices: &[[f64; 3]],
    orientations: Option<&[[f64; 4]]>,
    duration: f64,
    samples_per_segment: usize,
) -> Result<CartesianSamples> {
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
    let mut turns = orientations.map(|o| vec![o[0]]);
    let mut start = 0.0;
    for (k, (w, length)) in vertices.windows(2).zip(&lengths).enumerate() {
        let span = duration * length / total;
        for i in 1..=samples_per_segment {
            let tau = i as f64 / samples_per_segment as f64;
            let sigma = min_jerk(tau);
            times.push(start + span * tau);
            points.push([0, 1, 2].map(|j| w[0][j] + sigma * (w[1][j] - w[0][j])));
            if let (Some(turns), Some(o)) = (turns.as_mut(), orientations) {
                turns.push(slerp(o[k], o[k + 1], sigma));
            }
        }
        start += span;
    }
    Ok(CartesianSamples { times, points, orientations: turns })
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
    let samples = CartesianSamples { times: times.to_vec(), points: points.to_vec(), orientations: None };
    pose_path(model, frame, offset, &samples, q_seed, &IkOptions::default())
}

/// [`cartesian_path`] through the samples' poses: with orientations, the 6-D inverse kinematics
/// at every sample (a redundant arm pulled toward `q_seed`'s posture in the null space), else
/// the position alone. Fails naming `path.points` and the index of the sample out of reach,
/// reachable only outside the joint limits or at a singularity, or where a joint would jump
/// (another branch of the solution).
pub fn pose_path(
    model: &Multibody,
    frame: FrameId,
    offset: [f64; 3],
    samples: &CartesianSamples,
    q_seed: &[f64],
    options: &IkOptions,
) -> Result<PiecewisePath> {
    let CartesianSamples { times, points, orientations } = samples;
    options.validate()?;
    check_finite("offset", &offset)?;
    check_len("path.times", points.len(), times.len())?;
    check_finite("path.points", points.as_flattened())?;
    check_len("q_seed", model.dof(), q_seed.len())?;
    check_finite("q_seed", q_seed)?;
    let mut rotations = Vec::new();
    if let Some(o) = orientations {
        check_len("path.orientations", points.len(), o.len())?;
        for q in o {
            rotations.push(rotation_from_quaternion("path.orientations", *q)?);
        }
    }
    let mut ik = Ik::new(model, frame, offset, options, q_seed);
    let n = model.dof();
    let mut q = q_seed.to_vec();
    let mut start = q_seed.to_vec();
    let mut rows: Vec<f64> = Vec::with_capacity(points.len() * n);
    for (i, point) in points.iter().enumerate() {
        let goal = Goal { position: *point, rotation: rotations.get(i).copied() };
        if i >= 2 {
            predict(&rows[(i - 2) * n..], &times[i - 2..=i], &mut start);
        }
        let next = ik
            .solve(goal, &start)
            .map_err(|f| Error::invalid("path.points", format!("point {i} {point:?}: {}", f.describe(model))))?;
        if let Some(k) = (0..q.len()).find(|&k| i > 0 && (next[k] - q[k]).abs() > MAX_JUMP) {
            return Err(Error::invalid(
                "path.points",
                format!(
                    "point {i} {point:?}: joint `{}` jumps {:.3} from point {} (another branch of the solution, or near a singularity? sample more densely)",
                    model.joint_names()[k],
                    next[k] - q[k],
                    i - 1
                ),
            ));
        }
        q = next;
        rows.extend_from_slice(&q);
        start.copy_from_slice(&q);
    }
    PiecewisePath::spline(times, &rows, model.dof(), Boundary::Clamped)
}

/// The start of the next sample's iterations: the last two solutions `last` (`2 × dof`, in
/// order) extrapolated linearly in time to `times[2]` (`times`: the three samples' times [s]),
/// into `start`. The solution then lies within a second difference of the start, not a first
/// one: fewer iterations to the same fixed point.
fn predict(last: &[f64], times: &[f64], start: &mut [f64]) {
    let n = start.len();
    let ratio = (times[2] - times[1]) / (times[1] - times[0]);
    // Times that do not increase are refused later (by the spline); no extrapolation for them.
    let ratio = if ratio.is_finite() { ratio.clamp(0.0, 2.0) } else { 0.0 };
    for (k, s) in start.iter_mut().enumerate() {
        *s = last[n + k] + ratio * (last[n + k] - last[k]);
    }
}
