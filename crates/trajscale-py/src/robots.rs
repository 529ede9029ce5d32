//! Python `PositioningTool` (the paper's robot) and its task, numpy in and out.

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use trajscale::{ArmCom, Dynamics, Error, PaperTask as CorePaperTask, PiecewisePath, PositioningTool as CoreTool};

use crate::errors::{to_py, IntoPyResult, ShapeError};
use crate::paths::{NativePath, Sampled};
use crate::tracking::NativeTaskMap;

/// A finite joint vector of length 2, or a typed error naming `field`.
fn pair(field: &'static str, a: &PyReadonlyArray1<'_, f64>) -> PyResult<[f64; 2]> {
    let s = a.as_slice()?;
    let [x, y] = s else {
        return Err(ShapeError::new_err(format!("`{field}` has length {}, expected 2", s.len())));
    };
    if let Some(index) = s.iter().position(|v| !v.is_finite()) {
        return Err(to_py(Error::NonFinite { field, index }));
    }
    Ok([*x, *y])
}

/// A length-2 result as a numpy array.
fn joints(py: Python<'_>, values: [f64; 2]) -> Bound<'_, PyArray1<f64>> {
    PyArray1::from_slice(py, &values)
}

/// The paper's 2-DOF positioning tool with its gas spring (docs/positioning-tool.md):
/// `q = [q1 (m), q2 (rad)]`, `τ = [τ1 (N), τ2 (N·m)]`. `payload` [kg] and viscous `friction`
/// `(b1 [N·s/m], b2 [N·m·s/rad])` are the plant's unknowns (0 in the controller's model).
/// Immutable: may be shared between threads; pickle and copy keep its parameters.
#[pyclass(module = "trajscale._core", frozen)]
pub struct PositioningTool {
    pub inner: CoreTool,
}

#[pymethods]
impl PositioningTool {
    #[new]
    #[pyo3(signature = (payload = 0.0, friction = (0.0, 0.0)))]
    fn new(payload: f64, friction: (f64, f64)) -> PyResult<Self> {
        let inner = CoreTool::nominal().with_payload(payload).py()?.with_friction([friction.0, friction.1]).py()?;
        Ok(Self { inner })
    }

    /// Joint torques `τ = M(q)·q̈ + h(q, q̇)` [N, N·m].
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
        ddq: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut tau = [0.0; 2];
        trajscale::inverse_dynamics(&self.inner, q.as_slice()?, dq.as_slice()?, ddq.as_slice()?, &mut tau).py()?;
        Ok(joints(py, tau))
    }

    /// Accelerations `q̈ = M⁻¹(τ − h)` [m/s², rad/s²].
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
        tau: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut ddq = [0.0; 2];
        trajscale::forward_dynamics(&self.inner, q.as_slice()?, dq.as_slice()?, tau.as_slice()?, &mut ddq).py()?;
        Ok(joints(py, ddq))
    }

    /// Mass matrix `M(q)` (2×2) [kg, kg·m, kg·m²].
    fn mass_matrix<'py>(&self, py: Python<'py>, q: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = pair("q", &q)?;
        let mut m = [0.0; 4];
        self.inner.mass_matrix(&q, &mut m);
        m.to_vec().into_pyarray(py).reshape([2, 2])
    }

    /// Bias `h(q, q̇) = C·q̇ + g + f_gs + f_fric` [N, N·m].
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, dq, mut h) = (pair("q", &q)?, pair("dq", &dq)?, [0.0; 2]);
        self.inner.bias(&q, &dq, &mut h);
        Ok(joints(py, h))
    }

    /// Static torque `h(q, 0)`: gravity and the spring's static force [N, N·m].
    fn gravity<'py>(&self, py: Python<'py>, q: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, mut g) = (pair("q", &q)?, [0.0; 2]);
        self.inner.gravity(&q, &mut g);
        Ok(joints(py, g))
    }

    /// The part of the bias linear in `q̇` (spring damping, friction) [N, N·m].
    fn velocity_linear<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, dq, mut v) = (pair("q", &q)?, pair("dq", &dq)?, [0.0; 2]);
        self.inner.velocity_linear(&q, &dq, &mut v);
        Ok(joints(py, v))
    }

    /// The arm's centre of mass `[x, y]` [m].
    fn com<'py>(&self, py: Python<'py>, q: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(joints(py, CoreTool::com(pair("q", &q)?)))
    }

    /// Actuator limits `[250 N, 12 N·m]` of the real machine.
    #[getter]
    fn torque_limits(&self) -> (f64, f64) {
        let l = self.inner.torque_limits();
        (l[0], l[1])
    }

    /// Plant-only payload [kg].
    #[getter]
    fn payload(&self) -> f64 {
        self.inner.payload()
    }

    /// Plant-only viscous friction `(b1, b2)`.
    #[getter]
    fn friction(&self) -> (f64, f64) {
        let f = self.inner.friction();
        (f[0], f[1])
    }

    /// Number of joints (2).
    #[getter]
    fn dof(&self) -> usize {
        2
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let tool = &slf.get().inner;
        let friction = tool.friction();
        Ok((slf.get_type().into_any(), (tool.payload(), (friction[0], friction[1])).into_pyobject(slf.py())?))
    }

    fn __repr__(&self) -> String {
        format!("PositioningTool(payload={}, friction={:?})", self.inner.payload(), self.inner.friction())
    }
}

/// The arm's CoM as a native task map, for `TaskError(arm_com_map(), scale=R)`.
#[pyfunction]
pub fn arm_com_map() -> NativeTaskMap {
    NativeTaskMap { inner: Arc::new(ArmCom), factory: Some("arm_com_map") }
}

/// The paper's task: the CoM circle (centre (0.18, 0.75) m, R = 0.08 m, 2 s quintic).
#[pyfunction]
pub fn paper_task_info() -> (f64, f64, f64, f64, (f64, f64)) {
    let task = CorePaperTask::paper();
    let q0 = task.start_joint_positions().unwrap_or([f64::NAN; 2]);
    (task.centre[0], task.centre[1], task.radius, task.duration, (q0[0], q0[1]))
}

/// The paper's joint path through `samples` points (quintic Hermite between them).
#[pyfunction]
#[pyo3(signature = (samples = 401))]
pub fn paper_joint_path(py: Python<'_>, samples: usize) -> PyResult<Bound<'_, Sampled>> {
    let inner: PiecewisePath = CorePaperTask::paper().joint_path(samples).py()?;
    Bound::new(py, PyClassInitializer::from(NativePath { inner }).add_subclass(Sampled))
}

/// The CoM reference `(p, dp, ddp)` [m, m/s, m/s²] of the paper's task at original time `s` [s].
#[pyfunction]
pub fn paper_com_reference(s: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let c = CorePaperTask::paper().com_reference(s);
    (c.p, c.dp, c.ddp)
}
