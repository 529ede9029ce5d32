//! One run of the paper's task on the positioning tool, described directly on the core and
//! independently of the scenario runner (`trajscale-scenario`, which `run`, `reproduce`,
//! `compare`, `sweep` and `tune` use): the reference its tests check the shipped paper scenarios
//! against bit for bit, and the workload of the simulation benchmark and the profiling example.
//! Its run length and Hollerbach's sample count restate the runner's rules on purpose, so that
//! the test compares two derivations.

use super::PaperTask;
use crate::controller::{ComputedTorque, PidConfig};
use crate::error::{check_positive, Error, Result};
use crate::metric::ErrorMetric;
use crate::nearest::NearestConfig;
use crate::path::{Path, PiecewisePath};
use crate::robot::{constants::TORQUE_LIMITS, ArmCom, PositioningTool};
use crate::sim::{simulate, Faults, PayloadChange, Plant, SimConfig, Trace};
use crate::source::{hollerbach_rate, ErrorScaling, FixedTiming, TorqueLimited, TorqueLimitedConfig, DEFAULT_MIN_RATE};
use crate::time_scaler::{ScalerConfig, TimeScaler};
use crate::tracking::TrackingScaler;

/// The spec's controller for the positioning tool: `ω = 10` rad/s (`K_d = 30`, `K_p = 300`,
/// `K_i = 1000`), limits `[250 N, 12 N·m]`.
pub fn paper_controller_config() -> PidConfig {
    PidConfig::triple_pole(10.0, &TORQUE_LIMITS).expect("the paper's gains are valid")
}

/// How the reference is timed in a run.
#[derive(Debug, Clone, PartialEq)]
pub enum Timing {
    /// No time scaling: the task's own timing.
    Nominal,
    /// A path retimed offline (e.g. uniformly or time-optimally), run at its own timing.
    Offline(PiecewisePath),
    /// The error-based on-line scaler, optionally with the nearest-point modification.
    ErrorBased {
        /// The scaler's configuration (its duration is the task's).
        scaler: ScalerConfig,
        /// The nearest-point modification, if used.
        nearest: Option<NearestConfig>,
    },
    /// Torque-limited on-line scaling ([`TorqueLimited`], after Dahl & Nielsen) on the
    /// controller's nominal model with the nominal limits and its `K_p`, `K_d`.
    TorqueLimited {
        /// Fraction [1] in `[0, 1)` of each limit kept for the feedback.
        margin: f64,
        /// Gain [1/s] of the rate's return to 1.
        gain: f64,
    },
}

/// Everything that defines one run of the paper's task.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperRun {
    /// The reference's timing.
    pub timing: Timing,
    /// The task (circle, duration, start state).
    pub task: PaperTask,
    /// Samples of the joint path (≥ 2).
    pub path_samples: usize,
    /// Plant-only payload [kg].
    pub payload: f64,
    /// Plant-only viscous friction `[b1 (N·s/m), b2 (N·m·s/rad)]`.
    pub friction: [f64; 2],
    /// Real torque limits as a fraction of the nominal ones (in (0, ∞)).
    pub limit_scale: f64,
    /// Controller's triple pole [rad/s].
    pub omega: f64,
    /// Start at the path's first point instead of the task's offset start.
    pub start_on_path: bool,
    /// Sensor faults.
    pub faults: Faults,
    /// A payload change mid-motion.
    pub payload_change: Option<PayloadChange>,
    /// Control period [s].
    pub dt: f64,
    /// RK4 steps per control period.
    pub substeps: usize,
    /// Time after the end of the motion [s].
    pub extra_time: f64,
}

impl PaperRun {
    /// The spec's set-up (friction `b2 = 1.5`, no payload, nominal limits, 1 kHz) with `timing`.
    pub fn new(timing: Timing) -> Self {
        Self {
            timing,
            task: PaperTask::paper(),
            path_samples: 401,
            payload: 0.0,
            friction: [0.0, 1.5],
            limit_scale: 1.0,
            omega: 10.0,
            start_on_path: false,
            faults: Faults::default(),
            payload_change: None,
            dt: 1e-3,
            substeps: 1,
            extra_time: 1.0,
        }
    }

    /// The joint path of the task.
    pub fn path(&self) -> Result<PiecewisePath> {
        self.task.joint_path(self.path_samples)
    }

    /// Latest clock time the run can reach [s]: the slowest possible motion plus the extra time.
    pub fn max_time(&self) -> f64 {
        let slowest = match &self.timing {
            Timing::Nominal => self.task.duration,
            Timing::Offline(path) => path.duration(),
            Timing::ErrorBased { scaler, .. } => scaler.duration / scaler.min_rate,
            Timing::TorqueLimited { .. } => self.task.duration / DEFAULT_MIN_RATE,
        };
        slowest + self.extra_time + self.dt
    }

    /// Hollerbach's uniform time scaling of the task's path as an offline timing: the largest
    /// constant rate that keeps the NOMINAL model's torques (no friction, no payload) within the
    /// nominal limits `[250 N, 12 N·m]` (never the plant's, nor `limit_scale`), checked at ten
    /// times the path's samples, and the path retimed at that rate (exactly `θ(c·t)`,
    /// [`PiecewisePath::time_scaled`]). Fails as [`hollerbach_rate`] does.
    pub fn hollerbach_timing(&self) -> Result<Timing> {
        let path = self.path()?;
        let samples = self.path_samples.saturating_sub(1).saturating_mul(10).saturating_add(1);
        let rate = hollerbach_rate(&PositioningTool::nominal(), &path, &TORQUE_LIMITS, samples)?;
        Ok(Timing::Offline(path.time_scaled(rate)?))
    }

    /// Runs the closed loop and returns its trace.
    pub fn simulate(&self) -> Result<Trace> {
        let mut trace = Trace::default();
        self.simulate_into(&mut trace, &|| false)?;
        Ok(trace)
    }

    /// Runs the closed loop into `trace` (reusing its allocations); `interrupt` as in
    /// [`simulate`].
    pub fn simulate_into(&self, trace: &mut Trace, interrupt: &dyn Fn() -> bool) -> Result<()> {
        check_positive("limit_scale", self.limit_scale)?;
        check_positive("omega", self.omega)?;
        let plant_model = PositioningTool::nominal().with_payload(self.payload)?.with_friction(self.friction)?;
        let after = match self.payload_change {
            Some(change) => Some((change.t, plant_model.with_payload(change.payload)?)),
            None => None,
        };
        let plant = Plant { model: plant_model, after };
        let mut controller =
            ComputedTorque::new(PositioningTool::nominal(), PidConfig::triple_pole(self.omega, &TORQUE_LIMITS)?)?;
        let limits = TORQUE_LIMITS.map(|l| l * self.limit_scale);
        let cfg = SimConfig {
            dt: self.dt,
            substeps: crate::sim::Substeps::Fixed(self.substeps),
            extra_time: self.extra_time,
            ..SimConfig::new(&limits, self.max_time())
        };
        let q0 =
            if self.start_on_path { self.task.joint_reference(0.0)?.q } else { self.task.start_joint_positions()? };
        let metric = ErrorMetric::new(ArmCom, self.task.radius)?;
        let path = self.path()?;
        match &self.timing {
            Timing::Nominal => {
                let mut source = FixedTiming::new(path, metric);
                simulate(
                    &plant,
                    &mut controller,
                    &mut source,
                    &ArmCom,
                    &q0,
                    &[0.0; 2],
                    &cfg,
                    &self.faults,
                    trace,
                    interrupt,
                )
            }
            Timing::Offline(retimed) => {
                let mut source = FixedTiming::new(retimed.clone(), metric);
                simulate(
                    &plant,
                    &mut controller,
                    &mut source,
                    &ArmCom,
                    &q0,
                    &[0.0; 2],
                    &cfg,
                    &self.faults,
                    trace,
                    interrupt,
                )
            }
            Timing::ErrorBased { scaler, nearest } => {
                if (scaler.duration - path.duration()).abs() > 1e-12 {
                    return Err(Error::invalid("duration", "the scaler's duration must be the task's"));
                }
                let tracking = TrackingScaler::new(path, TimeScaler::new(*scaler)?, metric, *nearest)?;
                let mut source = ErrorScaling::new(tracking);
                simulate(
                    &plant,
                    &mut controller,
                    &mut source,
                    &ArmCom,
                    &q0,
                    &[0.0; 2],
                    &cfg,
                    &self.faults,
                    trace,
                    interrupt,
                )
            }
            Timing::TorqueLimited { margin, gain } => {
                let config = TorqueLimitedConfig {
                    gain: *gain,
                    ..TorqueLimitedConfig::from_controller(controller.config(), *margin, self.dt)
                };
                let mut source = TorqueLimited::new(path, PositioningTool::nominal(), metric, config)?;
                simulate(
                    &plant,
                    &mut controller,
                    &mut source,
                    &ArmCom,
                    &q0,
                    &[0.0; 2],
                    &cfg,
                    &self.faults,
                    trace,
                    interrupt,
                )
            }
        }
    }
}
