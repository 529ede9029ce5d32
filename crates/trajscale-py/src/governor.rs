//! The governed, jerk-limited rate on the Python `TimeScaler` and `TrackingScaler`: override,
//! pause / resume / stop, progress and the speed-scaling factor (docs/smooth-scaling.md),
//! written once for both through the core's `Governed`, with `Progress` and `StopReport`.

use pyo3::prelude::*;
use trajscale::SpeedFactorUnit;

/// Progress of the motion for an execution monitor (after the last update).
#[pyclass(module = "trajscale._core", frozen, get_all)]
pub struct Progress {
    /// Original time `s` [s].
    s: f64,
    /// Fraction of the path done, `s / T_orig` [1].
    fraction: f64,
    /// Rate `ṡ` [1].
    rate: f64,
    /// Remaining time at the current rate [s] (inf at rest, 0 once finished).
    remaining: f64,
    /// Bound on the remaining time [s] whatever the error does (as long as the override is not
    /// lowered and no pause or stop comes; inf while paused, stopped or at override 0).
    remaining_bound: f64,
    /// Paused (at rest or on the way there).
    paused: bool,
    /// Stopped (at rest or on the way there).
    stopped: bool,
    /// `s` has reached `T_orig`.
    finished: bool,
    /// The deadline (`max_duration`) cannot be met any more at the fastest allowed rate.
    late: bool,
}

#[pymethods]
impl Progress {
    fn __repr__(&self) -> String {
        format!(
            "Progress(s={}, fraction={}, rate={}, remaining={}, remaining_bound={}, paused={}, stopped={}, finished={}, late={})",
            self.s,
            self.fraction,
            self.rate,
            self.remaining,
            self.remaining_bound,
            py_bool(self.paused),
            py_bool(self.stopped),
            py_bool(self.finished),
            py_bool(self.late)
        )
    }
}

fn py_bool(b: bool) -> &'static str {
    if b {
        "True"
    } else {
        "False"
    }
}

impl From<trajscale::Progress> for Progress {
    fn from(p: trajscale::Progress) -> Self {
        // Exhaustive: a field added to the core's `Progress` fails to compile here until this
        // class has it too (`tests/python/test_config_mirrors.py` then checks the stub and repr).
        let trajscale::Progress { s, fraction, rate, remaining, remaining_bound, paused, stopped, finished, late } = p;
        Self { s, fraction, rate, remaining, remaining_bound, paused, stopped, finished, late }
    }
}

/// Where a stop brings the motion to rest.
#[pyclass(module = "trajscale._core", frozen, get_all)]
pub struct StopReport {
    /// Clock time [s] at which the rate reaches 0.
    t_rest: f64,
    /// Original time `s` [s] where the reference comes to rest.
    s_rest: f64,
}

#[pymethods]
impl StopReport {
    fn __repr__(&self) -> String {
        format!("StopReport(t_rest={}, s_rest={})", self.t_rest, self.s_rest)
    }
}

impl From<trajscale::StopReport> for StopReport {
    fn from(r: trajscale::StopReport) -> Self {
        let trajscale::StopReport { t_rest, s_rest } = r; // exhaustive, as for `Progress`
        Self { t_rest, s_rest }
    }
}

/// The unit of `speed_factor(percent)`.
pub fn unit(percent: bool) -> SpeedFactorUnit {
    if percent {
        SpeedFactorUnit::Percent
    } else {
        SpeedFactorUnit::Fraction
    }
}

/// The `#[pymethods]` block of a class whose `inner` implements the core's `Governed` (and has a
/// `reset()`) and whose `last` is the last `Tick`: the class's own methods (given), the governor's
/// and the time scaler's readings, written once here for every such class.
macro_rules! governor_methods {
    ($class:ty, $($own:tt)*) => {
        #[pymethods]
        impl $class {
            $($own)*

            /// Back to the start of the motion.
            fn reset(slf: &Bound<'_, Self>) -> PyResult<()> {
                let mut this = exclusive(slf)?;
                this.inner.reset();
                this.last = None;
                Ok(())
            }

            /// Original time `s` [s] at the last update.
            #[getter]
            fn s(slf: &Bound<'_, Self>) -> PyResult<f64> {
                Ok(trajscale::Governed::time_scaler(&shared(slf)?.inner).s())
            }

            /// Current rate `ds/dt` [1] (0 once finished).
            #[getter]
            fn rate(slf: &Bound<'_, Self>) -> PyResult<f64> {
                Ok(trajscale::Governed::time_scaler(&shared(slf)?.inner).rate())
            }

            /// Offset `b` [s] of the time map `s = a·t + b`.
            #[getter]
            fn offset(slf: &Bound<'_, Self>) -> PyResult<f64> {
                Ok(trajscale::Governed::time_scaler(&shared(slf)?.inner).offset())
            }

            /// Clock time [s] at which the motion ends under the current map.
            #[getter]
            fn travel_time(slf: &Bound<'_, Self>) -> PyResult<f64> {
                Ok(trajscale::Governed::time_scaler(&shared(slf)?.inner).travel_time())
            }

            /// Whether `s` has reached the path's end.
            #[getter]
            fn finished(slf: &Bound<'_, Self>) -> PyResult<bool> {
                Ok(trajscale::Governed::time_scaler(&shared(slf)?.inner).finished())
            }

            /// Whether the last update fired a check.
            #[getter]
            fn checked(slf: &Bound<'_, Self>) -> PyResult<bool> {
                Ok(shared(slf)?.last.is_some_and(|t| t.checked))
            }

            /// Warning flag: the last update's clock went backwards or was not finite, so it was
            /// ignored.
            #[getter]
            fn clock_ignored(slf: &Bound<'_, Self>) -> PyResult<bool> {
                Ok(shared(slf)?.last.is_some_and(|t| t.status == trajscale::Status::ClockIgnored))
            }

            /// The rate limits `(rate_accel [1/s], rate_jerk [1/s²])`, or None (the paper's map).
            #[getter]
            fn rate_limits(slf: &Bound<'_, Self>) -> PyResult<Option<(f64, f64)>> {
                Ok(trajscale::Governed::rate_limits(&shared(slf)?.inner).map(|l| (l.rate_accel, l.rate_jerk)))
            }

            /// The operator override [1] in [0, 1] (1 without rate limits).
            #[getter]
            fn speed_override(slf: &Bound<'_, Self>) -> PyResult<f64> {
                Ok(trajscale::Governed::speed_override(&shared(slf)?.inner))
            }

            /// Sets the operator override [1] in [0, 1], at any time (needs rate limits).
            fn set_override(slf: &Bound<'_, Self>, fraction: f64) -> PyResult<()> {
                trajscale::Governed::set_override(&mut exclusive(slf)?.inner, fraction).py()
            }

            /// Brings the rate to 0 along the jerk-limited profile and holds `s` (needs rate
            /// limits).
            fn pause(slf: &Bound<'_, Self>) -> PyResult<()> {
                trajscale::Governed::pause(&mut exclusive(slf)?.inner).py()
            }

            /// Returns from a pause to the governed rate (fails after a stop).
            fn resume(slf: &Bound<'_, Self>) -> PyResult<()> {
                trajscale::Governed::resume(&mut exclusive(slf)?.inner).py()
            }

            /// Brakes as fast as the rate limits allow, for good (until `reset`); says when and
            /// where the motion comes to rest.
            fn stop(slf: &Bound<'_, Self>) -> PyResult<crate::governor::StopReport> {
                Ok(trajscale::Governed::stop(&mut exclusive(slf)?.inner).py()?.into())
            }

            /// Progress after the last update.
            fn progress(slf: &Bound<'_, Self>) -> PyResult<crate::governor::Progress> {
                Ok(trajscale::Governed::progress(&shared(slf)?.inner).into())
            }

            /// The rate as the speed-scaling factor of `control_msgs/msg/SpeedScalingFactor`: `ṡ`,
            /// or `100·ṡ` with `percent=True`.
            #[pyo3(signature = (percent = false))]
            fn speed_factor(slf: &Bound<'_, Self>, percent: bool) -> PyResult<f64> {
                Ok(trajscale::Governed::speed_factor(&shared(slf)?.inner, crate::governor::unit(percent)))
            }
        }
    };
}

pub(crate) use governor_methods;
