//! PyO3 + numpy adapters of the trajscale core, built as `trajscale._core`.

mod baselines;
mod convert;
mod errors;
mod frozen;
mod governor;
mod multibody;
mod paths;
mod robots;
mod scaler;
mod sim;
mod speed_aware;
mod state;
mod tracking;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    convert::preload(m.py())?;
    errors::register(m)?;
    m.add_class::<paths::NativePath>()?;
    m.add_class::<paths::Quintic>()?;
    m.add_class::<paths::Spline>()?;
    m.add_class::<paths::Sampled>()?;
    m.add_class::<scaler::SemiConstant>()?;
    m.add_class::<scaler::Hyperbolic>()?;
    m.add_class::<speed_aware::SpeedAware>()?;
    m.add_class::<scaler::TimeScaler>()?;
    m.add_class::<governor::Progress>()?;
    m.add_class::<governor::StopReport>()?;
    m.add_class::<tracking::NativeTaskMap>()?;
    m.add_class::<tracking::JointError>()?;
    m.add_class::<tracking::TaskError>()?;
    m.add_class::<tracking::Nearest>()?;
    m.add_class::<tracking::TrackingScaler>()?;
    m.add_class::<robots::PositioningTool>()?;
    multibody::register(m)?;
    m.add_function(wrap_pyfunction!(robots::arm_com_map, m)?)?;
    m.add_function(wrap_pyfunction!(robots::paper_task_info, m)?)?;
    m.add_function(wrap_pyfunction!(robots::paper_joint_path, m)?)?;
    m.add_function(wrap_pyfunction!(robots::paper_com_reference, m)?)?;
    m.add_function(wrap_pyfunction!(baselines::hollerbach, m)?)?;
    m.add_function(wrap_pyfunction!(paths::restore_path, m)?)?;
    m.add_function(wrap_pyfunction!(scaler::restore_time_scaler, m)?)?;
    m.add_function(wrap_pyfunction!(scaler::scaler_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(scaler::policy_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(tracking::restore_tracking, m)?)?;
    sim::register(m)?;
    m.add("STATUS_WORKING", trajscale::Status::Working as i32)?;
    m.add("STATUS_FINISHED", trajscale::Status::Finished as i32)?;
    m.add("STATUS_CLOCK_IGNORED", trajscale::Status::ClockIgnored as i32)?;
    Ok(())
}
