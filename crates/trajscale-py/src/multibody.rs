//! Python `Multibody` (a URDF robot's rigid-body model), its inverse kinematics and Cartesian
//! paths, numpy in and out.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use std::collections::BTreeMap;

use trajscale::robot::multibody::{self as core_mb, CartesianSamples, IkOptions};
use trajscale::{Dynamics, Error, FrameId, FramePoint, JointKind, Multibody as CoreMultibody, UrdfOptions};

use crate::errors::{to_py, IntoPyResult, ShapeError};
use crate::paths::{NativePath, Spline};
use crate::tracking::NativeTaskMap;

/// `array` as a slice of `len = n`, finite, or a typed error naming `field`.
fn checked<'a>(field: &'static str, array: &'a PyReadonlyArray1<'_, f64>, n: usize) -> PyResult<&'a [f64]> {
    let s = array.as_slice()?;
    if s.len() != n {
        return Err(to_py(Error::SizeMismatch { field, expected: n, got: s.len() }));
    }
    if let Some(index) = s.iter().position(|v| !v.is_finite()) {
        return Err(to_py(Error::NonFinite { field, index }));
    }
    Ok(s)
}

/// A finite 3-vector, or a typed error naming `field`.
fn finite3(field: &'static str, v: &[f64; 3]) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(to_py(Error::NonFinite { field, index })),
        None => Ok(()),
    }
}

/// Rows of an `(n, 3)` array of points.
fn points3(field: &'static str, array: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 3]>> {
    let view = array.as_array();
    if view.ncols() != 3 {
        return Err(ShapeError::new_err(format!("`{field}` must have shape (n, 3), got {:?}", view.shape())));
    }
    Ok(view.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// Sample times `(n,)` [s] and points `(n, 3)` [m].
type Samples<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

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
    /// The frame called `frame`, or the tool frame.
    fn frame_id(&self, frame: Option<&str>) -> PyResult<FrameId> {
        match frame {
            Some(name) => self.inner.frame(name).py(),
            None => Ok(self.inner.tool_frame()),
        }
    }

    fn state<'a>(
        &self,
        q: &'a PyReadonlyArray1<'_, f64>,
        dq: &'a PyReadonlyArray1<'_, f64>,
    ) -> PyResult<(&'a [f64], &'a [f64])> {
        Ok((checked("q", q, self.inner.dof())?, checked("dq", dq, self.inner.dof())?))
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
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.effort_limits())
    }

    /// Joint forces `τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q)` (recursive Newton–Euler).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
        ddq: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut tau = vec![0.0; self.inner.dof()];
        self.inner.inverse_dynamics(q.as_slice()?, dq.as_slice()?, ddq.as_slice()?, &mut tau).py()?;
        Ok(tau.into_pyarray(py))
    }

    /// Joint accelerations `q̈ = M⁻¹(τ − C·q̇ − g)`.
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
        tau: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut ddq = vec![0.0; self.inner.dof()];
        self.inner.forward_dynamics(q.as_slice()?, dq.as_slice()?, tau.as_slice()?, &mut ddq).py()?;
        Ok(ddq.into_pyarray(py))
    }

    /// The joint-space mass matrix `M(q)` (dof × dof).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.dof();
        let mut m = vec![0.0; n * n];
        self.inner.mass_matrix(checked("q", &q, n)?, &mut m);
        m.into_pyarray(py).reshape([n, n])
    }

    /// The bias `h(q, q̇) = C(q, q̇)·q̇ + g(q)`.
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, dq) = self.state(&q, &dq)?;
        let mut h = vec![0.0; self.inner.dof()];
        self.inner.bias(q, dq, &mut h);
        Ok(h.into_pyarray(py))
    }

    /// The gravity torque `g(q)`.
    fn gravity<'py>(&self, py: Python<'py>, q: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut g = vec![0.0; self.inner.dof()];
        self.inner.gravity(checked("q", &q, self.inner.dof())?, &mut g);
        Ok(g.into_pyarray(py))
    }

    /// World position [m] of the point at `offset` [m] in `frame`'s coordinates.
    #[pyo3(signature = (q, frame = None, offset = [0.0; 3]))]
    fn frame_position<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        frame: Option<&str>,
        offset: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (id, q) = (self.frame_id(frame)?, checked("q", &q, self.inner.dof())?);
        finite3("offset", &offset)?;
        let mut p = [0.0; 3];
        self.inner.frame_position(q, id, offset, &mut p);
        Ok(PyArray1::from_slice(py, &p))
    }

    /// Linear Jacobian (3 × dof) of that point in world-aligned axes [m/rad or 1].
    #[pyo3(signature = (q, frame = None, offset = [0.0; 3]))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        frame: Option<&str>,
        offset: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.dof();
        let (id, q) = (self.frame_id(frame)?, checked("q", &q, n)?);
        finite3("offset", &offset)?;
        let mut jac = vec![0.0; 3 * n];
        self.inner.frame_jacobian(q, id, offset, &mut jac);
        jac.into_pyarray(py).reshape([3, n])
    }

    /// A new model with a point mass `mass` [kg] at `offset` [m] in `frame`'s coordinates.
    #[pyo3(signature = (mass, frame = None, offset = [0.0; 3]))]
    fn with_payload(&self, mass: f64, frame: Option<&str>, offset: [f64; 3]) -> PyResult<Self> {
        let inner = self.inner.with_payload(mass, self.frame_id(frame)?, offset).py()?;
        Ok(Self { inner: Arc::new(inner), urdf_path: self.urdf_path.clone() })
    }

    /// Joint positions putting the point at `offset` in `frame` at `target` [m] (damped least
    /// squares from `q_seed`, within the joint limits). A `ConfigError` on `target` says why not.
    #[pyo3(signature = (target, q_seed, frame = None, offset = [0.0; 3], tolerance = 1e-10, max_iterations = 500))]
    #[allow(clippy::too_many_arguments)]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        target: [f64; 3],
        q_seed: PyReadonlyArray1<'py, f64>,
        frame: Option<&str>,
        offset: [f64; 3],
        tolerance: f64,
        max_iterations: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let options = IkOptions { tolerance, max_iterations, ..IkOptions::default() };
        let id = self.frame_id(frame)?;
        let q = core_mb::inverse_kinematics(&self.inner, id, offset, target, q_seed.as_slice()?, &options).py()?;
        Ok(q.into_pyarray(py))
    }

    /// The joint path (a `Spline`) moving the point at `offset` in `frame` through `points`
    /// `(n, 3)` [m] at `times` `(n,)` [s], by inverse kinematics from `q_seed`. A `ConfigError`
    /// on `path.points` names the first point out of reach or outside the joint limits.
    #[pyo3(signature = (points, times, q_seed, frame = None, offset = [0.0; 3]))]
    fn cartesian_path<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
        times: PyReadonlyArray1<'py, f64>,
        q_seed: PyReadonlyArray1<'py, f64>,
        frame: Option<&str>,
        offset: [f64; 3],
    ) -> PyResult<Bound<'py, Spline>> {
        let id = self.frame_id(frame)?;
        let points = points3("path.points", &points)?;
        let inner =
            core_mb::cartesian_path(&self.inner, id, offset, &points, times.as_slice()?, q_seed.as_slice()?).py()?;
        Bound::new(py, PyClassInitializer::from(NativePath { inner }).add_subclass(Spline))
    }

    /// The world position of the point at `offset` in `frame` as a native task map (3-D, [m]),
    /// e.g. for `TaskError(robot.frame_point(), scale=radius)`.
    #[pyo3(signature = (frame = None, offset = [0.0; 3]))]
    fn frame_point(&self, frame: Option<&str>, offset: [f64; 3]) -> PyResult<NativeTaskMap> {
        let name = frame.unwrap_or(self.inner.tool_frame_name());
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
    vertices: PyReadonlyArray2<'py, f64>,
    duration: f64,
    samples_per_segment: usize,
) -> PyResult<Samples<'py>> {
    let vertices = points3("polyline.vertices", &vertices)?;
    samples_to_py(py, core_mb::polyline(&vertices, duration, samples_per_segment).py()?)
}

/// Registers `Multibody`, `circle_samples` and `polyline_samples` on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Multibody>()?;
    m.add_function(wrap_pyfunction!(circle_samples, m)?)?;
    m.add_function(wrap_pyfunction!(polyline_samples, m)?)?;
    Ok(())
}
