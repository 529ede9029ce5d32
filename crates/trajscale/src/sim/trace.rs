//! The record of a closed-loop run: one row per control tick, whole columns.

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
    /// Tracking error [%] against the reference in use.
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
}

impl Trace {
    /// An empty trace with room for `ticks` rows.
    pub fn with_capacity(dof: usize, dim: usize, ticks: usize) -> Self {
        let mut trace = Self { dof, dim, ..Self::default() };
        trace.reserve(ticks);
        trace
    }

    /// Makes room for `ticks` more rows in every column.
    pub fn reserve(&mut self, ticks: usize) {
        for column in [&mut self.t, &mut self.s, &mut self.rate, &mut self.travel_time, &mut self.error] {
            column.reserve(ticks);
        }
        let (dof, dim) = (self.dof, self.dim);
        for (column, width) in [
            (&mut self.q, dof),
            (&mut self.q_ref, dof),
            (&mut self.tau, dof),
            (&mut self.p, dim),
            (&mut self.p_ref, dim),
        ] {
            column.reserve(ticks * width);
        }
        self.saturated.reserve(ticks);
    }

    /// Number of ticks recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Clears every column, keeping the allocations.
    pub fn clear(&mut self) {
        for column in [&mut self.t, &mut self.s, &mut self.rate, &mut self.travel_time, &mut self.error] {
            column.clear();
        }
        for column in [&mut self.q, &mut self.q_ref, &mut self.tau, &mut self.p, &mut self.p_ref] {
            column.clear();
        }
        self.saturated.clear();
    }

    /// Largest error [%] over ticks with `from ≤ t ≤ to` [s] (non-finite entries ignored).
    pub fn max_error_between(&self, from: f64, to: f64) -> f64 {
        self.t
            .iter()
            .zip(&self.error)
            .filter(|(t, e)| **t >= from && **t <= to && e.is_finite())
            .fold(0.0, |m, (_, e)| m.max(*e))
    }
}

/// Figures of merit of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Summary {
    /// Clock time at which `s` reached the path's end [s] (the last travel time if it never did).
    pub travel_time: f64,
    /// Whether `s` reached the path's end.
    pub finished: bool,
    /// Largest error [%].
    pub max_error: f64,
    /// Largest error [%] in the second half of the motion (`travel_time/2 ≤ t ≤ travel_time`),
    /// after the start transient.
    pub max_error_2nd_half: f64,
    /// Root-mean-square error [%] over the motion (`t ≤ travel_time`).
    pub rms_error: f64,
    /// Length of the plant's task-space path [m].
    pub path_length: f64,
    /// Largest `|τ_i|` per joint (first two joints) [N or N·m].
    pub max_torque: [f64; 2],
    /// Time spent with a torque at a limit [s].
    pub saturation_time: f64,
}

impl Trace {
    /// The run's figures of merit; `dt` is the control period [s].
    pub fn summary(&self, dt: f64) -> Summary {
        let n = self.len();
        if n == 0 {
            return Summary::default();
        }
        // Every reference source reports a zero rate exactly once the path's end is reached.
        let finished_at = self.rate.iter().position(|r| *r == 0.0);
        let finished = finished_at.is_some();
        let travel_time = finished_at.map_or(self.travel_time[n - 1], |i| self.t[i]);
        let in_motion: Vec<f64> = self
            .t
            .iter()
            .zip(&self.error)
            .filter(|(t, e)| **t <= travel_time && e.is_finite())
            .map(|(_, e)| *e)
            .collect();
        let rms_error = if in_motion.is_empty() {
            f64::NAN
        } else {
            (in_motion.iter().map(|e| e * e).sum::<f64>() / in_motion.len() as f64).sqrt()
        };
        let path_length = self
            .p
            .chunks_exact(self.dim.max(1))
            .zip(self.p.chunks_exact(self.dim.max(1)).skip(1))
            .map(|(a, b)| crate::metric::distance(a, b))
            .sum();
        let mut max_torque = [0.0f64; 2];
        for row in self.tau.chunks_exact(self.dof.max(1)) {
            for (m, v) in max_torque.iter_mut().zip(row) {
                *m = m.max(v.abs());
            }
        }
        Summary {
            travel_time,
            finished,
            max_error: self.max_error_between(f64::NEG_INFINITY, f64::INFINITY),
            max_error_2nd_half: self.max_error_between(travel_time / 2.0, travel_time),
            rms_error,
            path_length,
            max_torque,
            saturation_time: self.saturated.iter().filter(|s| **s).count() as f64 * dt,
        }
    }
}
