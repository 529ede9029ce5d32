//! The record of a closed-loop run: one row per control tick, whole columns, for any number of
//! joints; and its figures of merit.

use crate::error::{Error, Result};
use crate::metric::distance;

/// Columns of a simulation, one entry per control tick (matrix columns row-major, `ticks × dof`
/// or `ticks × dim`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Number of joints.
    pub dof: usize,
    /// Dimension of the task-space point.
    pub dim: usize,
    /// Clock time [s].
    pub t: Vec<f64>,
    /// Original time [s].
    pub s: Vec<f64>,
    /// Rate `ds/dt` [1].
    pub rate: Vec<f64>,
    /// Current travel time [s].
    pub travel_time: Vec<f64>,
    /// Tracking error [%] against this tick's reference, or a check's own error at the tick it
    /// fires ([`crate::source::SourceSample::error`]).
    pub error: Vec<f64>,
    /// Plant joint positions.
    pub q: Vec<f64>,
    /// Joint position references.
    pub q_ref: Vec<f64>,
    /// Applied (saturated) torques [N or N·m].
    pub tau: Vec<f64>,
    /// Task-space point of the plant (e.g. the arm's CoM) [m].
    pub p: Vec<f64>,
    /// Task-space point of the reference [m].
    pub p_ref: Vec<f64>,
    /// Whether any applied torque was at a limit.
    pub saturated: Vec<bool>,
    /// The speed-aware policy's static part of the error at the last check [error unit] (NaN
    /// for other sources or before the first check).
    pub static_error: Vec<f64>,
    /// The speed-aware policy's predicted speed-dependent part at the last check [error unit].
    pub speed_error: Vec<f64>,
    /// Clock time [s] of the first tick at which the source reported the path's end (`None`:
    /// it never did).
    pub finish_time: Option<f64>,
}

impl Trace {
    /// An empty trace with room for `ticks` rows; fails (naming `ticks`) if they cannot be allocated.
    pub fn with_capacity(dof: usize, dim: usize, ticks: usize) -> Result<Self> {
        let mut trace = Self { dof, dim, ..Self::default() };
        trace.try_reserve(ticks)?;
        Ok(trace)
    }

    /// Makes room for `ticks` more rows in every column; fails with [`Error::InvalidConfig`]
    /// naming `ticks` if the memory cannot be had (instead of aborting the process).
    pub fn try_reserve(&mut self, ticks: usize) -> Result<()> {
        let too_many = || Error::invalid("ticks", format!("no memory for a trace of {ticks} ticks"));
        for column in [&mut self.t, &mut self.s, &mut self.rate, &mut self.travel_time, &mut self.error] {
            column.try_reserve(ticks).map_err(|_| too_many())?;
        }
        for column in [&mut self.static_error, &mut self.speed_error] {
            column.try_reserve(ticks).map_err(|_| too_many())?;
        }
        let (dof, dim) = (self.dof, self.dim);
        for (column, width) in [
            (&mut self.q, dof),
            (&mut self.q_ref, dof),
            (&mut self.tau, dof),
            (&mut self.p, dim),
            (&mut self.p_ref, dim),
        ] {
            let values = ticks.checked_mul(width).ok_or_else(too_many)?;
            column.try_reserve(values).map_err(|_| too_many())?;
        }
        self.saturated.try_reserve(ticks).map_err(|_| too_many())
    }

    /// Number of ticks recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Clears every column and the finish time, keeping the allocations.
    pub fn clear(&mut self) {
        for column in [&mut self.t, &mut self.s, &mut self.rate, &mut self.travel_time, &mut self.error] {
            column.clear();
        }
        for column in [&mut self.q, &mut self.q_ref, &mut self.tau, &mut self.p, &mut self.p_ref] {
            column.clear();
        }
        self.saturated.clear();
        self.static_error.clear();
        self.speed_error.clear();
        self.finish_time = None;
    }

    /// Largest finite error [%] over ticks with `from ≤ t ≤ to` [s]; NaN if there is none (no
    /// tick in the range, or every error in it non-finite, e.g. a sensor dropped out throughout).
    pub fn max_error_between(&self, from: f64, to: f64) -> f64 {
        self.t
            .iter()
            .zip(&self.error)
            .filter(|(t, e)| **t >= from && **t <= to && e.is_finite())
            .map(|(_, e)| *e)
            .reduce(f64::max)
            .unwrap_or(f64::NAN)
    }
}

/// Figures of merit of a run. Errors that are not finite (a failed sensor) are left out of the
/// error figures and counted in `non_finite_errors`; an error figure with no finite error to
/// take is NaN, never 0.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Summary {
    /// Clock time at which `s` reached the path's end [s] (the last travel time if it never did).
    pub travel_time: f64,
    /// Whether the source reported the path's end ([`Trace::finish_time`]).
    pub finished: bool,
    /// Largest finite error [%] (NaN if none is finite).
    pub max_error: f64,
    /// Largest finite error [%] in the second half of the motion (`travel_time/2 ≤ t ≤
    /// travel_time`), after the start transient (NaN if none is finite).
    pub max_error_2nd_half: f64,
    /// Root-mean-square of the finite errors [%] over the motion (`t ≤ travel_time`; NaN if none).
    pub rms_error: f64,
    /// Number of ticks whose error is not finite (NaN or infinite).
    pub non_finite_errors: usize,
    /// Length of the plant's task-space path [m].
    pub path_length: f64,
    /// Largest `|τ_i|` per joint [N or N·m] (`len = dof`).
    pub max_torque: Vec<f64>,
    /// Time spent with a torque at a limit [s].
    pub saturation_time: f64,
}

impl Trace {
    /// The run's figures of merit; `dt` is the control period [s].
    pub fn summary(&self, dt: f64) -> Summary {
        let n = self.len();
        if n == 0 {
            return Summary { max_torque: vec![0.0; self.dof], ..Summary::default() };
        }
        let travel_time = self.finish_time.unwrap_or(self.travel_time[n - 1]);
        let (sum, count) = self
            .t
            .iter()
            .zip(&self.error)
            .filter(|(t, e)| **t <= travel_time && e.is_finite())
            .fold((0.0, 0usize), |(sum, count), (_, e)| (sum + e * e, count + 1));
        let rms_error = if count == 0 { f64::NAN } else { (sum / count as f64).sqrt() };
        let dim = self.dim.max(1);
        let path_length =
            self.p.chunks_exact(dim).zip(self.p.chunks_exact(dim).skip(1)).map(|(a, b)| distance(a, b)).sum();
        let mut max_torque = vec![0.0f64; self.dof];
        for row in self.tau.chunks_exact(self.dof.max(1)) {
            for (m, v) in max_torque.iter_mut().zip(row) {
                *m = m.max(v.abs());
            }
        }
        Summary {
            travel_time,
            finished: self.finish_time.is_some(),
            max_error: self.max_error_between(f64::NEG_INFINITY, f64::INFINITY),
            max_error_2nd_half: self.max_error_between(travel_time / 2.0, travel_time),
            rms_error,
            non_finite_errors: self.error.iter().filter(|e| !e.is_finite()).count(),
            path_length,
            max_torque,
            saturation_time: self.saturated.iter().filter(|s| **s).count() as f64 * dt,
        }
    }
}
