//! Python `Multibody` (a URDF robot's rigid-body model), its inverse kinematics and Cartesian
//! paths, numpy in and out.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use std::collections::BTreeMap;

use trajscale::robot::multibody::{self as core_mb, CartesianSamples, IkOptions, PoseCombine};
use trajscale::robot::multibody::{FramePoseMap, FrameRotation};
use trajscale::robot::{MAX_LENGTH, MAX_STATE};
use trajscale::{Dynamics, Error, FrameId, FramePoint, JointKind, Multibody as CoreMultibody, UrdfOptions};

use crate::convert::{matrix, read_into, vector, zeros};
use crate::errors::{config_error, shape_error, to_py, IntoPyResult};
use crate::paths::{NativePath, Spline};
use crate::tracking::NativeTaskMap;

/// The array-like `obj` (a list, any numeric array) as `n` finite values of magnitude at most
/// [`MAX_STATE`], or a typed error naming `field`.
fn checked(field: &'static str, obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f64>> {
    let out = checked_vec(field, obj, n)?;
    if let Some(index) = out.iter().position(|v| !v.is_finite()) {
        return Err(to_py(Error::NonFinite { field, index }));
    }
    if let Some(i) = out.iter().position(|v| v.abs() > MAX_STATE) {
        return Err(config_error(field, format!("[{i}] = {:e} is beyond ±{MAX_STATE:e}", out[i])));
    }
    Ok(out)
}

/// The array-like `obj` as `n` values (accelerations, forces: the core checks them).
fn checked_vec(field: &'static str, obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f64>> {
    let mut out = zeros(n, field)?;
    read_into(obj, field, &mut out)?;
    Ok(out)
}

/// `values` computed by an unchecked model method, or a typed error if they overflowed.
fn finite_out(field: &'static str, values: Vec<f64>) -> PyResult<Vec<f64>> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(values)
    } else {
        Err(config_error(field, "the result overflows at these inputs (too large for the model)"))
    }
}

/// A finite 3-vector, or a typed error naming `field`.
fn finite3(field: &'static str, v: &[f64; 3]) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(to_py(Error::NonFinite { field, index })),
        None if v.iter().any(|x| x.abs() > MAX_LENGTH) => {
            Err(config_error(field, format!("{v:?} is beyond ±{MAX_LENGTH:e} m")))
        }
        None => Ok(()),
    }
}

/// Rows of an `(n, 3)` array of points.
fn points3(field: &'static str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 3]>> {
    let (values, rows, cols) = matrix(obj, field)?;
    if cols != 3 {
        return Err(shape_error(field, format!("`{field}` must have shape (n, 3), got ({rows}, {cols})")));
    }
    Ok(values.chunks_exact(3).map(|r| [r[0], r[1], r[2]]).collect())
}

/// Sample times `(n,)` [s] and points `(n, 3)` [m].
type Samples<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// Sample times `(n,)` [s], points `(n, 3)` [m] and quaternions `(n, 4)` `[x, y, z, w]`.
type PoseSamples<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// Rows of an `(n, 4)` array of quaternions `[x, y, z, w]`.
fn quaternions(field: &'static str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 4]>> {
    let (values, rows, cols) = matrix(obj, field)?;
    if cols != 4 {
        return Err(shape_error(field, format!("`{field}` must have shape (n, 4) [x, y, z, w], got ({rows}, {cols})")));
    }
    Ok(values.chunks_exact(4).map(|r| [r[0], r[1], r[2], r[3]]).collect())
}

/// `(times, points, quaternions)` as numpy arrays `(n,)`, `(n, 3)` and `(n, 4)`.
fn pose_samples_to_py(py: Python<'_>, s: CartesianSamples) -> PyResult<PoseSamples<'_>> {
    let n = s.points.len();
    let quats: Vec<f64> = s.orientations.unwrap_or_default().into_iter().flatten().collect();
    let (times, points) = samples_to_py(py, CartesianSamples { orientations: None, ..s })?;
    Ok((times, points, quats.into_pyarray(py).reshape([n, 4])?))
}

/// The combination of a pose error by name: `norm` or `larger`.
fn combine_of(name: &str) -> PyResult<PoseCombine> {
    match name {
        "norm" => Ok(PoseCombine::Norm),
        "larger" => Ok(PoseCombine::Larger),
        other => Err(config_error("combine", format!("must be \"norm\" or \"larger\", got {other:?}"))),
    }
}

/// `(times, points)` as numpy arrays `(n,)` and `(n, 3)`.
fn samples_to_py(py: Python<'_>, s: CartesianSamples) -> PyResult<Samples<'_>> {
    let n = s.points.len();
    let flat: Vec<f64> = s.points.into_iter().flatten().collect();
    Ok((s.times.into_pyarray(py), flat.into_pyarray(py).reshape([n, 3])?))
}

/// A robot's rigid-body model read from URDF (`trajscale.robots.load` builds it): joints in
/// Pinocchio's order, gravity `(0, 0, −9.81)` m/s² along the URDF's world z. Joint units:
/// [rad] or [m]; forces [N·m] or [N]. `frame` arguments name a URDF link (default: the tool).
#[pyclass(module = "trajscale._core", frozen)]
pub struct Multibody {
    pub inner: Arc<CoreMultibody>,
    urdf_path: Option<String>,
}

impl Multibody {
    /// The name `frame`, or the tool frame's.
    fn frame_name<'a>(&'a self, frame: Option<&'a str>) -> &'a str {
        frame.unwrap_or(self.inner.tool_frame_name())
    }

    /// The frame called `frame`, or the tool frame.
    fn frame_id(&self, frame: Option<&str>) -> PyResult<FrameId> {
        match frame {
            Some(name) => self.inner.frame(name).py(),
            None => Ok(self.inner.tool_frame()),
        }
    }

    fn state(&self, q: &Bound<'_, PyAny>, dq: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<f64>)> {
        Ok((checked("q", q, self.inner.dof())?, checked("dq", dq, self.inner.dof())?))
    }

    /// The arguments of a frame query, checked: the frame (default the tool's), the joints `q`
    /// (finite, `len = dof`) and the offset [m] (finite, within `MAX_LENGTH`).
    fn frame_args(
        &self,
        q: &Bound<'_, PyAny>,
        frame: Option<&str>,
        offset: &[f64; 3],
    ) -> PyResult<(FrameId, Vec<f64>)> {
        let (id, q) = (self.frame_id(frame)?, checked("q", q, self.inner.dof())?);
        finite3("offset", offset)?;
        Ok((id, q))
    }

    /// `solve(q, q̇, x, out)` of the dynamics, with the state checked and `x` (`x_field`, e.g.
    /// accelerations or forces: the core checks them) of length dof; `out` is `out_field`.
    fn solve<'py>(
        &self,
        py: Python<'py>,
        (q, dq): (&Bound<'py, PyAny>, &Bound<'py, PyAny>),
        (x_field, x): (&'static str, &Bound<'py, PyAny>),
        out_field: &'static str,
        solve: impl FnOnce(&CoreMultibody, &[f64], &[f64], &[f64], &mut [f64]) -> trajscale::Result<()>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.inner.dof();
        let mut out = zeros(n, out_field)?;
        let (q, dq) = self.state(q, dq)?;
        let x = checked_vec(x_field, x, n)?;
        solve(&self.inner, &q, &dq, &x, &mut out).py()?;
        Ok(out.into_pyarray(py))
    }
}

#[pymethods]
impl Multibody {
    /// The model of the URDF document `xml` (`urdf_path` is recorded): the chain from link `base`
    /// (default the root) to link `tip` (default every joint below `base`) moves, `locked`
    /// joints and every other are rigid at the given position [rad or m] (default 0), their mass
    /// kept; `tool_frame` defaults to `tip`, else the last link depth first.
    #[staticmethod]
    #[pyo3(signature = (xml, urdf_path = None, tool_frame = None, base = None, tip = None, locked = None))]
    fn from_urdf(
        xml: &str,
        urdf_path: Option<String>,
        tool_frame: Option<String>,
        base: Option<String>,
        tip: Option<String>,
        locked: Option<BTreeMap<String, f64>>,
    ) -> PyResult<Self> {
        let options = UrdfOptions { base, tip, locked: locked.unwrap_or_default(), tool_frame };
        let inner = CoreMultibody::from_urdf_str_with(xml, &options).py()?;
        Ok(Self { inner: Arc::new(inner), urdf_path })
    }

    /// The URDF file the model was read from (None if built from a string).
    #[getter]
    fn urdf_path(&self) -> Option<String> {
        self.urdf_path.clone()
    }

    /// The URDF robot's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_owned()
    }

    /// Number of moving joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Moving joints in kinematic-tree order (depth first from the base, as Pinocchio).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().to_vec()
    }

    /// Every frame (URDF link) name.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner.frame_names().to_vec()
    }

    /// The default end-effector frame: the one given, else the chain's tip link, else the last
    /// link depth first (the tip of a serial chain).
    #[getter]
    fn tool_frame(&self) -> String {
        self.inner.tool_frame_name().to_owned()
    }

    /// What each coordinate's joint is: `"revolute"` (also continuous) or `"prismatic"`.
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        let name = |k: &JointKind| match k {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        };
        self.inner.joint_kinds().iter().map(name).collect()
    }

    /// The URDF's `<dynamics>` per coordinate: `(damping [N·m·s/rad or N·s/m], friction [N·m or
    /// N])`, 0 where none is given.
    #[getter]
    fn joint_dynamics<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let d = self.inner.joint_dynamics();
        let damping: Vec<f64> = d.iter().map(|j| j.damping).collect();
        let friction: Vec<f64> = d.iter().map(|j| j.friction).collect();
        (damping.into_pyarray(py), friction.into_pyarray(py))
    }

    /// What the URDF held that the model accepted as given but a user should know, one sentence
    /// each (`trajscale.robots.load` shows them with `warnings.warn`).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings().iter().map(ToString::to_string).collect()
    }

    /// `(lower, upper)` joint position limits [rad or m] (±inf for continuous joints).
    #[getter]
    fn position_limits<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (lower, upper) = self.inner.position_limits();
        (PyArray1::from_slice(py, lower), PyArray1::from_slice(py, upper))
    }

    /// Joint velocity limits [rad/s or m/s].
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.velocity_limits())
    }

    /// Joint effort limits [N·m or N].
    #[getter]
    fn torque_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.torque_limits())
    }

    /// Joint forces `τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q)` (recursive Newton–Euler).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        ddq: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.solve(py, (q, dq), ("ddq", ddq), "tau", |m, q, dq, ddq, tau| m.inverse_dynamics(q, dq, ddq, tau))
    }

    /// Joint accelerations `q̈ = M⁻¹(τ − C·q̇ − g)`.
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.solve(py, (q, dq), ("tau", tau), "ddq", |m, q, dq, tau, ddq| m.forward_dynamics(q, dq, tau, ddq))
    }

    /// The joint-space mass matrix `M(q)` (dof × dof).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.dof();
        let mut m = vec![0.0; n * n];
        self.inner.mass_matrix(&checked("q", q, n)?, &mut m);
        finite_out("q", m)?.into_pyarray(py).reshape([n, n])
    }

    /// The bias `h(q, q̇) = C(q, q̇)·q̇ + g(q)`.
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, dq) = self.state(q, dq)?;
        let mut h = vec![0.0; self.inner.dof()];
        self.inner.bias(&q, &dq, &mut h);
        Ok(finite_out("dq", h)?.into_pyarray(py))
    }

    /// The gravity torque `g(q)`.
    fn gravity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut g = vec![0.0; self.inner.dof()];
        self.inner.gravity(&checked("q", q, self.inner.dof())?, &mut g);
        Ok(finite_out("q", g)?.into_pyarray(py))
    }

    /// World position [m] of the point at `offset` [m] in `frame`'s coordinates.
    #[pyo3(signature = (q, frame = None, offset = [0.0; 3]))]
    fn frame_position<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
        offset: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (id, q) = self.frame_args(q, frame, &offset)?;
        let mut p = [0.0; 3];
        self.inner.frame_position(&q, id, offset, &mut p);
        Ok(finite_out("offset", p.to_vec())?.into_pyarray(py))
    }

    /// Jacobian of that point in world-aligned axes: `kind = "point"` the linear one (3 × dof)
    /// [m/rad or 1]; `kind = "pose"` the 6 × dof frame Jacobian, linear rows first then the
    /// frame's angular velocity [rad/s per joint unit/s] (Pinocchio's `LOCAL_WORLD_ALIGNED`).
    #[pyo3(signature = (q, frame = None, offset = [0.0; 3], kind = "point"))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
        offset: [f64; 3],
        kind: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.dof();
        let (id, q) = self.frame_args(q, frame, &offset)?;
        let rows = match kind {
            "point" => 3,
            "pose" => 6,
            other => return Err(config_error("kind", format!("must be \"point\" or \"pose\", got {other:?}"))),
        };
        let mut jac = vec![0.0; rows * n];
        if rows == 3 {
            self.inner.frame_jacobian(&q, id, offset, &mut jac);
        } else {
            self.inner.frame_pose_jacobian(&q, id, offset, &mut jac);
        }
        finite_out("offset", jac)?.into_pyarray(py).reshape([rows, n])
    }

    /// The frame's placement: `(position (3,), rotation (3, 3))`, the position [m] of the point at
    /// `offset` [m] in the frame, the rotation's columns the frame's axes in world coordinates.
    #[pyo3(signature = (q, frame = None, offset = [0.0; 3]))]
    fn frame_pose<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
        offset: [f64; 3],
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)> {
        let (id, q) = self.frame_args(q, frame, &offset)?;
        let pose = self.inner.frame_pose(&q, id, offset);
        let rotation = pose.rotation.as_flattened().to_vec().into_pyarray(py).reshape([3, 3])?;
        Ok((PyArray1::from_slice(py, &pose.position), rotation))
    }

    /// A new model with a point mass `mass` [kg] at `offset` [m] in `frame`'s coordinates.
    #[pyo3(signature = (mass, frame = None, offset = [0.0; 3]))]
    fn with_payload(&self, mass: f64, frame: Option<&str>, offset: [f64; 3]) -> PyResult<Self> {
        let inner = self.inner.with_payload(mass, self.frame_id(frame)?, offset).py()?;
        Ok(Self { inner: Arc::new(inner), urdf_path: self.urdf_path.clone() })
    }

    /// Joint positions putting the point at `offset` in `frame` at `target` [m] (damped least
    /// squares from `q_seed`, within the joint limits); with `orientation` (a quaternion `[x, y,
    /// z, w]`), also the frame's axes (the 6-D problem, a redundant arm pulled toward `q_seed`
    /// in the null space; `orientation_weight` [m/rad]). A `ConfigError` on `target` says why not.
    #[pyo3(signature = (target, q_seed, frame = None, offset = [0.0; 3], tolerance = 1e-10, max_iterations = 500, orientation = None, orientation_weight = 0.2))]
    #[allow(clippy::too_many_arguments)]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        target: [f64; 3],
        q_seed: &Bound<'py, PyAny>,
        frame: Option<&str>,
        offset: [f64; 3],
        tolerance: f64,
        max_iterations: usize,
        orientation: Option<[f64; 4]>,
        orientation_weight: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let options = IkOptions {
            tolerance,
            angle_tolerance: tolerance,
            max_iterations,
            orientation_weight,
            ..IkOptions::default()
        };
        let id = self.frame_id(frame)?;
        let seed = &checked("q_seed", q_seed, self.inner.dof())?;
        let q = match orientation {
            None => core_mb::inverse_kinematics(&self.inner, id, offset, target, seed, &options).py()?,
            Some(quaternion) => {
                let rotation = core_mb::rotation_from_quaternion("orientation", quaternion).py()?;
                core_mb::pose_inverse_kinematics(&self.inner, id, offset, target, rotation, seed, &options).py()?
            }
        };
        Ok(q.into_pyarray(py))
    }

    /// The joint path (a `Spline`) moving the point at `offset` in `frame` through `points`
    /// `(n, 3)` [m] at `times` `(n,)` [s], by inverse kinematics from `q_seed`. `orientations`:
    /// None (the position alone), `"seed"` (the frame's orientation at `q_seed`, held), one
    /// quaternion `[x, y, z, w]` (held) or one per point `(n, 4)`. A `ConfigError` on
    /// `path.points` names the first point out of reach, outside the joint limits, singular or
    /// where the joints would jump to another branch.
    #[pyo3(signature = (points, times, q_seed, frame = None, offset = [0.0; 3], orientations = None))]
    #[allow(clippy::too_many_arguments)]
    fn cartesian_path<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        times: &Bound<'py, PyAny>,
        q_seed: &Bound<'py, PyAny>,
        frame: Option<&str>,
        offset: [f64; 3],
        orientations: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, Spline>> {
        let id = self.frame_id(frame)?;
        let points = points3("path.points", points)?;
        let seed = &checked("q_seed", q_seed, self.inner.dof())?;
        let samples = CartesianSamples { times: vector(times, "times")?, points, orientations: None };
        let samples = match orientations {
            None => samples,
            Some(o) if o.extract::<String>().is_ok_and(|s| s == "seed") => {
                finite3("offset", &offset)?;
                samples.with_orientation(self.inner.frame_pose(seed, id, offset).quaternion()).py()?
            }
            Some(o) => match o.extract::<[f64; 4]>() {
                Ok(quaternion) => samples.with_orientation(quaternion).py()?,
                Err(_) => {
                    let orientations = quaternions("path.orientations", o).map_err(|_| {
                        shape_error(
                            "orientations",
                            "`orientations` must be None, \"seed\", a quaternion (4,) or (n, 4)".into(),
                        )
                    })?;
                    CartesianSamples { orientations: Some(orientations), ..samples }
                }
            },
        };
        let inner = core_mb::pose_path(&self.inner, id, offset, &samples, seed, &IkOptions::default()).py()?;
        Bound::new(py, PyClassInitializer::from(NativePath { inner }).add_subclass(Spline))
    }

    /// The pose of `frame` (its position at `offset`) as a native task map of dimension 12 for a
    /// pose error: `TaskError(robot.frame_pose_map(angle_scale=1.0), scale=0.001)` measures in
    /// mm with 1° counting as `angle_scale` [mm/deg] (> 0); `combine = "norm"`: `√(Δp² + (L·θ)²)`,
    /// `"larger"`: `max(Δp, L·θ)` (two channels, the larger counts).
    #[pyo3(signature = (frame = None, offset = [0.0; 3], angle_scale = 1.0, combine = "norm"))]
    fn frame_pose_map(
        &self,
        frame: Option<&str>,
        offset: [f64; 3],
        angle_scale: f64,
        combine: &str,
    ) -> PyResult<NativeTaskMap> {
        let name = self.frame_name(frame);
        let length = core_mb::length_per_radian(angle_scale).py()?;
        let map = FramePoseMap::new(self.inner.clone(), name, offset, length, combine_of(combine)?).py()?;
        Ok(NativeTaskMap { inner: Arc::new(map), factory: None })
    }

    /// The rotation of `frame` as a native task map of dimension 9 (the matrix / √2): the
    /// `rotation_map` of an angular speed cap (`set_caps(tool_angular_speed=…)`).
    #[pyo3(signature = (frame = None))]
    fn frame_rotation(&self, frame: Option<&str>) -> PyResult<NativeTaskMap> {
        let map = FrameRotation::new(self.inner.clone(), self.frame_name(frame)).py()?;
        Ok(NativeTaskMap { inner: Arc::new(map), factory: None })
    }

    /// The world position of the point at `offset` in `frame` as a native task map (3-D, [m]),
    /// e.g. for `TaskError(robot.frame_point(), scale=radius)`.
    #[pyo3(signature = (frame = None, offset = [0.0; 3]))]
    fn frame_point(&self, frame: Option<&str>, offset: [f64; 3]) -> PyResult<NativeTaskMap> {
        let name = self.frame_name(frame);
        Ok(NativeTaskMap { inner: Arc::new(FramePoint::new(self.inner.clone(), name, offset).py()?), factory: None })
    }

    fn __repr__(&self) -> String {
        format!(
            "Multibody({:?}, dof={}, tool_frame={:?})",
            self.inner.name(),
            self.inner.dof(),
            self.inner.tool_frame_name()
        )
    }
}

/// One revolution of a circle: `(times (n,), points (n, 3))`, minimum-jerk angle over
/// `duration` [s], counter-clockwise about `normal`.
#[pyfunction]
pub fn circle_samples(
    py: Python<'_>,
    center: [f64; 3],
    radius: f64,
    normal: [f64; 3],
    duration: f64,
    samples: usize,
) -> PyResult<Samples<'_>> {
    samples_to_py(py, core_mb::circle(center, radius, normal, duration, samples).py()?)
}

/// Straight segments through `vertices` `(m, 3)` [m], at rest at each vertex, sampled
/// `samples_per_segment` times each: `(times (n,), points (n, 3))`.
#[pyfunction]
pub fn polyline_samples<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    duration: f64,
    samples_per_segment: usize,
) -> PyResult<Samples<'py>> {
    let vertices = points3("polyline.vertices", vertices)?;
    samples_to_py(py, core_mb::polyline(&vertices, duration, samples_per_segment).py()?)
}

/// The [`circle_samples`] with the tool turning with the circle: orientation `start` `[x, y,
/// z, w]` at the start, turned about `normal` by the circle's angle (same timing law):
/// `(times (n,), points (n, 3), quaternions (n, 4))`.
#[pyfunction]
pub fn circle_pose_samples(
    py: Python<'_>,
    center: [f64; 3],
    radius: f64,
    normal: [f64; 3],
    duration: f64,
    samples: usize,
    start: [f64; 4],
) -> PyResult<PoseSamples<'_>> {
    pose_samples_to_py(py, core_mb::circle_turning(center, radius, normal, duration, samples, start).py()?)
}

/// The [`polyline_samples`] with a quaternion `[x, y, z, w]` per vertex `(m, 4)`, slerped on
/// the position's timing law: `(times (n,), points (n, 3), quaternions (n, 4))`.
#[pyfunction]
pub fn polyline_pose_samples<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    orientations: &Bound<'py, PyAny>,
    duration: f64,
    samples_per_segment: usize,
) -> PyResult<PoseSamples<'py>> {
    let vertices = points3("polyline.vertices", vertices)?;
    let orientations = quaternions("polyline.orientations", orientations)?;
    pose_samples_to_py(py, core_mb::polyline_poses(&vertices, &orientations, duration, samples_per_segment).py()?)
}

/// The unit quaternion `[x, y, z, w]` (`w ≥ 0`) of a rotation matrix `(3, 3)`.
#[pyfunction]
pub fn quaternion_from_rotation<'py>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (r, rows, cols) = matrix(rotation, "rotation")?;
    if (rows, cols) != (3, 3) {
        return Err(shape_error("rotation", format!("`rotation` must have shape (3, 3), got ({rows}, {cols})")));
    }
    let m = [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[3 * i + j]));
    Ok(PyArray1::from_slice(py, &core_mb::quaternion_from_rotation(&m)))
}

/// Registers `Multibody`, the Cartesian sample generators and the quaternion helper on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Multibody>()?;
    m.add_function(wrap_pyfunction!(circle_samples, m)?)?;
    m.add_function(wrap_pyfunction!(polyline_samples, m)?)?;
    m.add_function(wrap_pyfunction!(circle_pose_samples, m)?)?;
    m.add_function(wrap_pyfunction!(polyline_pose_samples, m)?)?;
    m.add_function(wrap_pyfunction!(quaternion_from_rotation, m)?)?;
    Ok(())
}
