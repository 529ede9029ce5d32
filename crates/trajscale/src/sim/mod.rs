//! Closed-loop simulation: plant, controller and reference source at a fixed control period,
//! the plant integrated between samples with the torque held (zero-order hold), by RK4, a
//! Rosenbrock method or semi-implicit Euler, the last two with implicit joint damping
//! ([`Integrator`]).

mod integrator;
mod sensor;
mod trace;

pub use integrator::{
    Integrator, Substeps, DIVERGED_CAUSE, MAX_ADAPTIVE_SUBSTEPS, MAX_AUTO_SUBSTEPS, RK4_STEP_RATIO,
    ROSENBROCK_TOLERANCE,
};
pub use sensor::{Faults, PayloadChange};
pub use trace::{Summary, Trace};

use crate::controller::Controller;
use crate::error::{check_finite, check_len, check_positive, Error, Result};
use crate::metric::TaskMap;
use crate::robot::Dynamics;
use crate::source::{ReferenceSource, SourceSample};
use crate::tracking::Reference;
use integrator::Stepper;
use sensor::Sensor;

/// Most control ticks a run may have (`max_time / dt`): 10⁸, a day at 1 kHz, whose trace of a
/// 2-joint arm already takes 12 GB. Longer runs are refused before they start.
pub const MAX_TICKS: usize = 100_000_000;

/// Ticks between two calls of a run's interrupt hook.
pub const INTERRUPT_EVERY: usize = 1000;

/// Timing of a closed-loop run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Control period [s] (the spec: 1 ms).
    pub dt: f64,
    /// How the plant is integrated over a period.
    pub integrator: Integrator,
    /// Integration steps per control period.
    pub substeps: Substeps,
    /// How long the run goes on after `s` reaches the path's end [s].
    pub extra_time: f64,
    /// Hard end of the run [s], finished or not.
    pub max_time: f64,
    /// The real actuator limits of the plant [N or N·m] (`len = dof`; may be below the
    /// controller's nominal ones).
    pub torque_limits: Vec<f64>,
}

impl SimConfig {
    /// 1 kHz control, the integrator picked per run ([`Integrator::Auto`]: RK4 for a plant
    /// without joint damping, else Rosenbrock with its steps chosen by its error estimate), 1 s
    /// after the end, at most `max_time` [s].
    pub fn new(torque_limits: &[f64], max_time: f64) -> Self {
        Self {
            dt: 1e-3,
            integrator: Integrator::Auto,
            substeps: Substeps::Auto,
            extra_time: 1.0,
            max_time,
            torque_limits: torque_limits.to_vec(),
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        check_positive("dt", self.dt)?;
        check_positive("max_time", self.max_time)?;
        if self.substeps == Substeps::Fixed(0) {
            return Err(Error::invalid("substeps", "must be at least 1"));
        }
        if !(self.extra_time >= 0.0 && self.extra_time.is_finite()) {
            return Err(Error::invalid("extra_time", format!("must be finite and >= 0, got {}", self.extra_time)));
        }
        if let Some(bad) = self.torque_limits.iter().find(|l| !(**l > 0.0)) {
            return Err(Error::invalid("torque_limits", format!("must be > 0, got {bad}")));
        }
        let ticks = self.max_time / self.dt;
        if !(ticks < MAX_TICKS as f64) {
            return Err(Error::invalid(
                "max_time",
                format!(
                    "max_time / dt = {ticks:.3e} ticks, at most {MAX_TICKS} allowed (shorten max_time or raise dt)"
                ),
            ));
        }
        Ok(())
    }

    /// Most ticks the run can record: every `k·dt ≤ max_time` plus the one that ends the loop.
    fn max_ticks(&self) -> usize {
        (self.max_time / self.dt) as usize + 2
    }
}

/// The plant: its model before and, if the payload changes mid-motion, after the change.
#[derive(Debug, Clone)]
pub struct Plant<D> {
    /// Model from the start.
    pub model: D,
    /// Clock time [s] and model after a change, if any.
    pub after: Option<(f64, D)>,
}

impl<D: Dynamics> Plant<D> {
    /// A plant that never changes.
    pub fn new(model: D) -> Self {
        Self { model, after: None }
    }

    fn at(&self, t: f64) -> &D {
        match &self.after {
            Some((switch, model)) if t >= *switch => model,
            _ => &self.model,
        }
    }
}

/// Runs plant, controller and source from state `(q0, dq0)` until the source finishes plus
/// `extra_time` (or `max_time`), appending one row per tick to `trace` (cleared first, its room
/// for the longest possible run reserved up front; `task` gives the task-space columns).
/// `interrupt` is called every [`INTERRUPT_EVERY`] ticks: `true` stops the run with
/// [`Error::Interrupted`], the trace holding the ticks so far (pass `&|| false` for none).
/// Fails on bad sizes, on a run longer than [`MAX_TICKS`] or whose trace does not fit in memory,
/// on a plant too stiff for [`Substeps::Auto`], or if the plant's state diverges (the error names
/// the time, the joint, the likely cause and the key to change).
#[allow(clippy::too_many_arguments)]
pub fn simulate<Pl: Dynamics, C: Controller, R: ReferenceSource, K: TaskMap>(
    plant: &Plant<Pl>,
    controller: &mut C,
    source: &mut R,
    task: &K,
    q0: &[f64],
    dq0: &[f64],
    cfg: &SimConfig,
    faults: &Faults,
    trace: &mut Trace,
    interrupt: &dyn Fn() -> bool,
) -> Result<()> {
    cfg.validate()?;
    let n = plant.model.dof();
    for (field, len) in [("q0", q0.len()), ("dq0", dq0.len()), ("torque_limits", cfg.torque_limits.len())] {
        check_len(field, n, len)?;
    }
    check_len("controller dof", n, controller.dof())?;
    check_len("source dof", n, source.dof())?;
    check_len("task dof", n, task.dof())?;
    check_finite("q0", q0)?;
    check_finite("dq0", dq0)?;
    if let Some((_, after)) = &plant.after {
        check_len("plant dof after the change", n, after.dof())?;
    }
    let models: Vec<&Pl> = std::iter::once(&plant.model).chain(plant.after.as_ref().map(|(_, m)| m)).collect();
    let stepper = Stepper::new(cfg.integrator, cfg.substeps, &models, q0, cfg.dt)?;
    let mut sim = Loop::new(n, task.dim(), q0, dq0, faults, stepper);
    controller.reset();
    source.reset();
    trace.clear();
    *trace = Trace { dof: n, dim: task.dim(), ..std::mem::take(trace) };
    // Room for the longest possible run, so that no push reallocates (memory the run never
    // reaches is never touched); an impossible size is an error here, not an abort later.
    trace.try_reserve(cfg.max_ticks()).map_err(|_| {
        Error::invalid("max_time", format!("no memory for the trace of {} ticks (max_time / dt)", cfg.max_ticks()))
    })?;
    let mut end = cfg.max_time;
    for k in 0.. {
        let t = k as f64 * cfg.dt;
        if t > end + 1e-9 {
            break;
        }
        if k % INTERRUPT_EVERY == 0 && k > 0 && interrupt() {
            return Err(Error::Interrupted { t });
        }
        let sample = sim.control(t, cfg, controller, source);
        if sample.finished && trace.finish_time.is_none() {
            trace.finish_time = Some(t);
            end = (t + cfg.extra_time).min(cfg.max_time);
        }
        sim.record(t, &sample, task, trace);
        let estimate = source.estimate();
        trace.static_error.push(estimate.map_or(f64::NAN, |e| e.static_error));
        trace.speed_error.push(estimate.map_or(f64::NAN, |e| e.speed_error));
        sim.stepper.period(plant.at(t), t + cfg.dt, cfg.dt, &mut sim.q, &mut sim.dq, &sim.tau)?;
    }
    Ok(())
}

/// The loop's state and buffers (allocated once per run).
struct Loop {
    q: Vec<f64>,
    dq: Vec<f64>,
    q_meas: Vec<f64>,
    dq_meas: Vec<f64>,
    q_held: Vec<f64>,
    dq_held: Vec<f64>,
    tau: Vec<f64>,
    saturated: bool,
    reference: Reference,
    sensor: Sensor,
    p: Vec<f64>,
    stepper: Stepper,
}

impl Loop {
    fn new(n: usize, dim: usize, q0: &[f64], dq0: &[f64], faults: &Faults, stepper: Stepper) -> Self {
        Self {
            q: q0.to_vec(),
            dq: dq0.to_vec(),
            q_meas: q0.to_vec(),
            dq_meas: dq0.to_vec(),
            q_held: q0.to_vec(),
            dq_held: dq0.to_vec(),
            tau: vec![0.0; n],
            saturated: false,
            reference: Reference::new(n),
            sensor: Sensor::new(faults.clone()),
            p: vec![0.0; dim],
            stepper,
        }
    }

    /// Measure, get the reference, compute the torque to hold over the next period.
    fn control<C: Controller, R: ReferenceSource>(
        &mut self,
        t: f64,
        cfg: &SimConfig,
        controller: &mut C,
        source: &mut R,
    ) -> SourceSample {
        self.sensor.read(t, &self.q, &self.dq, &mut self.q_meas, &mut self.dq_meas);
        let sample = source.step(t, &self.q_meas, &self.dq_meas, &mut self.reference);
        // A failed sensor gives non-finite readings: the controller holds the last good ones.
        if self.q_meas.iter().chain(&self.dq_meas).all(|v| v.is_finite()) {
            self.q_held.copy_from_slice(&self.q_meas);
            self.dq_held.copy_from_slice(&self.dq_meas);
        }
        let r = &self.reference;
        self.saturated = match controller.step(cfg.dt, &self.q_held, &self.dq_held, &r.q, &r.dq, &r.ddq, &mut self.tau)
        {
            Ok(saturated) => saturated,
            Err(_) => {
                self.tau.fill(0.0);
                false
            }
        };
        for (tau, limit) in self.tau.iter_mut().zip(&cfg.torque_limits) {
            if tau.abs() >= *limit {
                *tau = tau.clamp(-limit, *limit);
                self.saturated = true;
            }
        }
        sample
    }

    fn record<K: TaskMap>(&mut self, t: f64, sample: &SourceSample, task: &K, trace: &mut Trace) {
        trace.t.push(t);
        trace.s.push(sample.s);
        trace.rate.push(sample.rate);
        trace.travel_time.push(sample.travel_time);
        trace.error.push(sample.error);
        trace.q.extend_from_slice(&self.q);
        trace.q_ref.extend_from_slice(&self.reference.q);
        trace.tau.extend_from_slice(&self.tau);
        task.point(&self.q, &mut self.p);
        trace.p.extend_from_slice(&self.p);
        task.point(&self.reference.q, &mut self.p);
        trace.p_ref.extend_from_slice(&self.p);
        trace.saturated.push(self.saturated);
    }
}
