//! Python adapters of the offline baselines: Hollerbach's uniform time scaling.

use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use trajscale::hollerbach_rate;

use crate::errors::IntoPyResult;
use crate::paths::{NativePath, Sampled};
use crate::robots::PositioningTool;

/// Hollerbach's uniform scaling: the largest constant rate `c` [1] such that `s = c·t` keeps
/// `|τ_i| ≤ torque_limits_i` [N, N·m] at `samples` points of `path` for `robot`'s model, and the
/// retimed path `θ(c·t)` (exactly; travel time `T_orig / c`).
#[pyfunction]
#[pyo3(signature = (robot, path, torque_limits, samples = 20001))]
pub fn hollerbach<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PositioningTool>,
    path: PyRef<'py, NativePath>,
    torque_limits: PyReadonlyArray1<'py, f64>,
    samples: usize,
) -> PyResult<(f64, Bound<'py, Sampled>)> {
    let rate = hollerbach_rate(&robot.inner, &path.inner, torque_limits.as_slice()?, samples).py()?;
    let retimed = path.inner.time_scaled(rate).py()?;
    Ok((rate, Bound::new(py, PyClassInitializer::from(NativePath { inner: retimed }).add_subclass(Sampled))?))
}
