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
        let rows = |width: usize| Vec::with_capacity(ticks * width);
        Self {
            dof,
            dim,
            t: rows(1),
            s: rows(1),
            rate: rows(1),
            travel_time: rows(1),
            error: rows(1),
            q: rows(dof),
            q_ref: rows(dof),
            tau: rows(dof),
            p: rows(dim),
            p_ref: rows(dim),
            saturated: Vec::with_capacity(ticks),
        }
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

    /// Largest error [%] over ticks with `t ≥ from` [s] (NaN entries ignored).
    pub fn max_error_from(&self, from: f64) -> f64 {
        self.t.iter().zip(&self.error).filter(|(t, e)| **t >= from && e.is_finite()).fold(0.0, |m, (_, e)| m.max(*e))
    }
}
