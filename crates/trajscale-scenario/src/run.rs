//! Running a scenario: one run's closed loop with its whole trace, or many runs (settings rows ×
//! unknowns) in parallel with their figures of merit, cancellable between runs.

use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use toml::Value;
use trajscale::sim::{simulate, Faults, Plant, SimConfig, Trace};
use trajscale::source::{
    hollerbach_rate, ErrorScaling, FixedTiming, ReferenceSource, TorqueLimited, TorqueLimitedConfig, DEFAULT_MIN_RATE,
};
use trajscale::{
    ComputedTorque, Controller, Dynamics, IndependentPid, Path, PdConfig, PdGravity, PidConfig, PiecewisePath,
    Remembered, ScalerConfig, TimeScaler, TrackingScaler,
};

use crate::build::{self, BuiltPath, Robot};
use crate::error::{core, Error, KeyError, KeyResult, Result};
use crate::load::{Run, Scenario, Timing};
use crate::schema::Settings;

/// Most control ticks a run may have (memory of its trace grows with them): longer runs are
/// refused before they start unless `sim.max_time` bounds them.
pub const MAX_TICKS: f64 = 1e7;

/// Most integration steps of the plant in a run (ticks × `sim.substeps`).
pub const MAX_PLANT_STEPS: f64 = 1e8;

/// A run ready to simulate: its settings and the objects built from them.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The run's name.
    pub name: String,
    /// Its timing.
    pub timing: Timing,
    /// Its resolved settings.
    pub settings: Settings,
    /// The robot.
    pub robot: Robot,
    path: BuiltPath,
    offline: Option<PiecewisePath>,
    /// The plan's travel time when it is stretched (retimed uniformly, no feedback) [s].
    stretch: Option<f64>,
    max_time: f64,
    source: String,
}

/// A run's figures of merit (errors in the run's error unit), as the core computes them.
pub type Metrics = trajscale::Summary;

impl Scenario {
    /// Builds run `run` with `settings` (its own, or with overrides); `offline` is the path a
    /// `toppra` timing runs (computed outside).
    pub fn prepare(&self, run: &Run, settings: Settings, offline: Option<PiecewisePath>) -> Result<Prepared> {
        let resolve = |f: &str| self.resolve(f);
        let file = |e: KeyError| e.in_file(&self.source);
        let robot = build::robot(&settings.robot, &resolve).map_err(file)?;
        let path = build::path(&settings.path, &robot, &resolve, &self.solved).map_err(file)?;
        self.finish(run, settings, robot, path, offline)
    }

    /// [`Scenario::prepare`] reusing an already built robot and path (same `robot` and `path` tables).
    fn prepare_like(&self, base: &Prepared, run: &Run, settings: Settings) -> Result<Prepared> {
        if settings.robot == base.settings.robot && settings.path == base.settings.path {
            self.finish(run, settings, base.robot.clone(), base.path.clone(), base.offline.clone())
        } else {
            self.prepare(run, settings, base.offline.clone())
        }
    }

    fn finish(
        &self,
        run: &Run,
        settings: Settings,
        robot: Robot,
        path: BuiltPath,
        offline: Option<PiecewisePath>,
    ) -> Result<Prepared> {
        let mut prepared = Prepared {
            name: run.name.clone(),
            timing: run.timing,
            settings,
            robot,
            path,
            offline,
            stretch: None,
            max_time: 0.0,
            source: self.source.clone(),
        };
        prepared.check().map_err(|e| e.in_file(&self.source))?;
        Ok(prepared)
    }

    /// Simulates run `name` and returns its trace and figures of merit.
    pub fn simulate(
        &self,
        name: &str,
        offline: Option<PiecewisePath>,
        cancel: &AtomicBool,
    ) -> Result<(Trace, Metrics)> {
        let run = self.find(name)?;
        let prepared = self.prepare(run, run.settings.clone(), offline)?;
        let mut trace = Trace::default();
        prepared.simulate_into(&mut trace, cancel)?;
        let metrics = trace.summary(prepared.settings.sim.dt);
        Ok((trace, metrics))
    }

    /// Run `run` prepared for every row of `rows` (each a list of overrides, see
    /// `Scenario::expand`); a row whose settings are invalid is its error (naming the key).
    pub fn variants(
        &self,
        run: &Run,
        rows: &[Vec<(String, Option<Value>)>],
        offline: Option<PiecewisePath>,
    ) -> Result<Vec<Result<Prepared>>> {
        let base = self.prepare(run, run.settings.clone(), offline)?;
        Ok(rows
            .iter()
            .map(|row| {
                let row = self.expand(&base.robot, row).map_err(|e| e.in_file(&self.source))?;
                let settings = run.with_overrides(&row).map_err(|e| e.in_file(&self.source))?;
                self.prepare_like(&base, run, settings)
            })
            .collect())
    }

    /// [`Scenario::variants`] of run `run`, each as the equal-time baseline: the run's path
    /// retimed uniformly (constant rate `T_path / T`, no feedback) to the travel time `T` [s] in
    /// `durations` (one per row), with the row's plant and controller.
    pub fn stretched_variants(
        &self,
        run: &Run,
        rows: &[Vec<(String, Option<Value>)>],
        durations: &[f64],
    ) -> Result<Vec<Result<Prepared>>> {
        if rows.len() != durations.len() {
            return Err(Error::new(
                &self.source,
                "",
                format!("{} rows but {} durations to stretch to", rows.len(), durations.len()),
            ));
        }
        let variants = self.variants(run, rows, None)?;
        Ok(variants.into_iter().zip(durations).map(|(prepared, &duration)| prepared?.stretched(duration)).collect())
    }

    /// Short names of overrides as full key paths: `payload` → `plant.payload.mass`, `limit_scale`
    /// → `plant.limit_scale`, `friction` (one number) → `plant.friction.viscous` on every revolute
    /// joint, a key of `[scaler]` (`t_check`) → `scaler.t_check`; full paths stay.
    pub(crate) fn expand(
        &self,
        robot: &Robot,
        row: &[(String, Option<Value>)],
    ) -> KeyResult<Vec<(String, Option<Value>)>> {
        row.iter()
            .map(|(key, value)| {
                Ok(match key.as_str() {
                    "payload" => ("plant.payload.mass".into(), value.clone()),
                    "limit_scale" => ("plant.limit_scale".into(), value.clone()),
                    "friction" => {
                        let b = match value {
                            Some(Value::Float(b)) => *b,
                            Some(Value::Integer(b)) => *b as f64,
                            _ => {
                                return Err(KeyError::new(
                                    "friction",
                                    "must be one number (viscous friction of each revolute joint)",
                                ))
                            }
                        };
                        let per_joint = robot.revolute.iter().map(|r| Value::Float(if *r { b } else { 0.0 })).collect();
                        ("plant.friction.viscous".into(), Some(Value::Array(per_joint)))
                    }
                    _ => (crate::full_key(key), value.clone()),
                })
            })
            .collect()
    }
}

/// Simulates every prepared run on `threads` threads (0: every core; more than the cores are
/// capped) and returns their figures of merit in order, a failed run as its error. Stops early
/// (the rest `Err(interrupted)`) once `cancel` is set.
pub fn simulate_many(runs: &[Result<Prepared>], threads: usize, cancel: &AtomicBool) -> Vec<Result<Metrics>> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = if threads == 0 { cores } else { threads.min(cores) };
    let work = || {
        runs.par_iter()
            .map_init(Trace::default, |trace, run| {
                let run = run.as_ref().map_err(Clone::clone)?;
                run.simulate_into(trace, cancel)?;
                Ok(trace.summary(run.settings.sim.dt))
            })
            .collect()
    };
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.install(work),
        Err(_) => work(),
    }
}

impl Prepared {
    /// Latest clock time the run can reach [s].
    pub fn max_time(&self) -> f64 {
        self.max_time
    }

    /// The controller's (nominal) model of the robot.
    pub fn nominal_model(&self) -> Box<dyn Dynamics> {
        self.robot.nominal()
    }

    /// The joint path.
    pub fn path(&self) -> &PiecewisePath {
        &self.path.path
    }

    /// This run as its equal-time baseline: the path retimed uniformly to `duration` [s] (rate
    /// `T_path / duration`), run at that fixed timing with no feedback, on the same plant,
    /// controller and error metric.
    pub fn stretched(mut self, duration: f64) -> Result<Prepared> {
        if !(duration.is_finite() && duration > 0.0) {
            let message = format!("the travel time to stretch run {:?} to must be > 0 s, got {duration}", self.name);
            return Err(Error::new(&self.source, "stretched", message));
        }
        self.timing = Timing::None;
        self.offline = None;
        self.stretch = Some(duration);
        self.check().map_err(|e| e.in_file(&self.source))?;
        Ok(self)
    }

    /// The travel time [s] of the plan when stretched ([`Prepared::stretched`]).
    pub fn stretch(&self) -> Option<f64> {
        self.stretch
    }

    /// The path a fixed timing follows: the plan stretched to its duration, if it is.
    fn fixed_path(&self) -> KeyResult<PiecewisePath> {
        let path = &self.path.path;
        match self.stretch {
            Some(duration) => path.time_scaled(path.duration() / duration).map_err(|e| core("stretched", e)),
            None => Ok(path.clone()),
        }
    }

    /// Cross-table checks (sizes against the robot, the timing's needs) and the run's length.
    fn check(&mut self) -> KeyResult<()> {
        let s = &self.settings;
        let n = self.robot.dof;
        if let Some(limits) = &s.controller.torque_limits {
            if limits.len() != n {
                return Err(KeyError::new(
                    "controller.torque_limits",
                    format!("has {} values for a robot of {n} joints", limits.len()),
                ));
            }
        }
        if let Some(start) = &s.sim.start {
            if start.len() != n {
                return Err(KeyError::new(
                    "sim.start",
                    format!("has {} values for a robot of {n} joints", start.len()),
                ));
            }
            crate::limits::check_start(&s.path, self.robot.position_limits(), start)?;
        }
        self.robot.plant(&s.plant, s.plant.payload.mass)?;
        build::metric(s, &self.robot, &self.path, Rc::new(self.robot.tool()))?;
        let duration = self.path.path.duration();
        // The scaler's checks that need the path's duration (the deadline against it).
        crate::schema::validate_scaler(&ScalerConfig { duration, ..s.scaler }).map_err(|e| e.under("scaler"))?;
        let slowest = match self.timing {
            Timing::None => self.stretch.unwrap_or(duration),
            Timing::Toppra | Timing::Hollerbach => self.offline.as_ref().map_or(duration, |p| p.duration()),
            Timing::Error | Timing::Nearest => {
                (duration / s.scaler.min_rate).min(s.scaler.max_duration.unwrap_or(f64::INFINITY))
            }
            Timing::TorqueLimited => duration / DEFAULT_MIN_RATE,
        };
        let natural = slowest + s.sim.extra_time + s.sim.dt;
        self.max_time = s.sim.max_time.unwrap_or(natural);
        if self.max_time / s.sim.dt > MAX_TICKS {
            let key = match s.sim.max_time {
                Some(_) => "sim.max_time",
                None if self.timing.error_based() && slowest > s.sim.extra_time => "scaler.min_rate",
                None => "sim.extra_time",
            };
            return Err(KeyError::new(
                key,
                format!(
                    "the run could last {:.3e} s, {:.3e} control ticks (at most {MAX_TICKS:e} are simulated); bound it with a smaller sim.max_time",
                    self.max_time,
                    self.max_time / s.sim.dt
                ),
            ));
        }
        // The plant's integration steps are bounded too: substeps multiply the work of each tick
        // (`"auto"` counts as one here; the core caps it at MAX_AUTO_SUBSTEPS per tick).
        let substeps = match s.sim.substeps() {
            trajscale::sim::Substeps::Fixed(k) => k,
            trajscale::sim::Substeps::Auto => 1,
        };
        let steps = self.max_time / s.sim.dt * substeps as f64;
        if steps > MAX_PLANT_STEPS {
            return Err(KeyError::new(
                "sim.substeps",
                format!(
                    "{} substeps over {:.3e} control ticks make {steps:.3e} plant steps (at most {MAX_PLANT_STEPS:e}); use fewer substeps or a smaller sim.max_time",
                    substeps,
                    self.max_time / s.sim.dt
                ),
            ));
        }
        Ok(())
    }

    fn torque_limits(&self) -> Vec<f64> {
        self.settings.controller.torque_limits.clone().unwrap_or_else(|| self.robot.torque_limits.clone())
    }

    /// Runs the closed loop into `trace` (reusing its allocations).
    pub fn simulate_into(&self, trace: &mut Trace, cancel: &AtomicBool) -> Result<()> {
        if cancel.load(Ordering::Relaxed) {
            return Err(Error::interrupted(&self.source));
        }
        let interrupt = || cancel.load(Ordering::Relaxed);
        self.run(trace, &interrupt).map_err(|e| match cancel.load(Ordering::Relaxed) {
            true => Error::interrupted(&self.source),
            false => Error::new(&self.source, e.key, format!("run {:?}: {}", self.name, e.message)),
        })
    }

    fn run(&self, trace: &mut Trace, interrupt: &dyn Fn() -> bool) -> std::result::Result<(), KeyError> {
        if self.timing == Timing::Toppra && self.offline.is_none() {
            return Err(KeyError::new(
                "timing",
                "toppra needs its time-optimal path, computed by Python's toppra (trajscale.scenario)",
            ));
        }
        let s = &self.settings;
        let n = self.robot.dof;
        let plant_model = self.robot.plant(&s.plant, s.plant.payload.mass)?;
        let after = match &s.plant.payload_change {
            Some(change) => Some((change.t, self.robot.plant(&s.plant, change.mass)?)),
            None => None,
        };
        let plant = Plant { model: plant_model, after };
        let limits = self.torque_limits();
        let q0 = s.sim.start.clone().unwrap_or_else(|| self.path.start.clone());
        let mut config = PidConfig::triple_pole(s.controller.omega, &limits).map_err(|e| core("controller", e))?;
        config.integral_limit = vec![s.controller.integral_limit; n];
        let tl_config = TorqueLimitedConfig {
            gain: s.torque_limited.gain,
            ..TorqueLimitedConfig::from_controller(&config, s.torque_limited.margin, s.sim.dt)
        };
        let mut controller = self.controller(config, &q0)?;
        let torque_limits: Vec<f64> = limits.iter().map(|l| l * s.plant.limit_scale).collect();
        let cfg = SimConfig {
            dt: s.sim.dt,
            integrator: s.sim.integrator(),
            substeps: s.sim.substeps(),
            extra_time: s.sim.extra_time,
            ..SimConfig::new(&torque_limits, self.max_time)
        };
        let dq0 = vec![0.0; n];
        let faults =
            Faults { noise_std: s.plant.sensor.noise_std, seed: s.plant.sensor.seed, dropout: s.plant.sensor.dropout };
        // The error (in tool space) and the trace ask for the same tool points each tick: one
        // map remembering them maps each once.
        let tool: Tool = Rc::new(Remembered::new(self.robot.tool()));
        let metric = build::metric(s, &self.robot, &self.path, tool.clone())?;
        let path = self.path.path.clone();
        let mut go = |source: &mut dyn ReferenceSourceDyn| -> KeyResult<()> {
            source
                .simulate(&plant, &mut controller, &tool, &q0, &dq0, &cfg, &faults, trace, interrupt)
                .map_err(|e| crate::diverged::diagnose(s, &self.robot, &q0, e))
        };
        match self.timing {
            Timing::None => go(&mut FixedTiming::new(self.fixed_path()?, metric)),
            Timing::Toppra => go(&mut FixedTiming::new(self.offline.clone().unwrap_or(path), metric)),
            Timing::Hollerbach => {
                let samples = path.knots().len().saturating_sub(1).saturating_mul(10).saturating_add(1);
                let rate =
                    hollerbach_rate(&self.robot.nominal(), &path, &limits, samples).map_err(|e| core("timing", e))?;
                go(&mut FixedTiming::new(path.time_scaled(rate).map_err(|e| core("timing", e))?, metric))
            }
            Timing::Error | Timing::Nearest => {
                let scaler = ScalerConfig { duration: path.duration(), ..s.scaler };
                let nearest = (self.timing == Timing::Nearest).then_some(s.scaler.nearest);
                let tracking =
                    TrackingScaler::new(path, TimeScaler::new(scaler).map_err(|e| core("scaler", e))?, metric, nearest)
                        .map_err(|e| core("scaler", e))?;
                go(&mut ErrorScaling::new(tracking))
            }
            Timing::TorqueLimited => {
                let mut source = TorqueLimited::new(path, self.robot.nominal(), metric, tl_config)
                    .map_err(|e| core("torque_limited", e))?;
                go(&mut source)
            }
        }
    }
}

impl Prepared {
    /// The `[controller]` law with the triple pole's gains `pid`: computed torque on the nominal
    /// model as they are; the model-free laws with each gain times the joint's inertia at the
    /// start `q0` (the diagonal of `M(q0)`), PD + gravity with the double pole at `−ω`.
    fn controller(&self, pid: PidConfig, q0: &[f64]) -> KeyResult<Box<dyn Controller>> {
        let err = |e| core("controller", e);
        let model = self.robot.nominal();
        let n = model.dof();
        let mut mass = vec![0.0; n * n];
        model.mass_matrix(q0, &mut mass);
        let inertia: Vec<f64> = (0..n).map(|i| mass[i * n + i]).collect();
        Ok(match self.settings.controller.kind.as_str() {
            "pd_gravity" => {
                let (kp, kd) = crate::pd_double_pole(self.settings.controller.omega);
                let config = PdConfig {
                    kp: inertia.iter().map(|j| kp * j).collect(),
                    kd: inertia.iter().map(|j| kd * j).collect(),
                    torque_limits: pid.torque_limits.clone(),
                };
                Box::new(PdGravity::new(model, config).map_err(err)?)
            }
            "independent_pid" => Box::new(IndependentPid::new(pid.times_inertia(&inertia).map_err(err)?).map_err(err)?),
            _ => Box::new(ComputedTorque::new(model, pid).map_err(err)?),
        })
    }
}

type Law = Box<dyn Controller>;

/// The tool map of a run (the core's `simulate` takes a sized task map).
type Tool = Rc<dyn trajscale::TaskMap>;

/// The simulation called on a source of any type (one call site for every timing).
trait ReferenceSourceDyn {
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &mut self,
        plant: &Plant<Box<dyn Dynamics>>,
        controller: &mut Law,
        tool: &Tool,
        q0: &[f64],
        dq0: &[f64],
        cfg: &SimConfig,
        faults: &Faults,
        trace: &mut Trace,
        interrupt: &dyn Fn() -> bool,
    ) -> trajscale::Result<()>;
}

impl<R: ReferenceSource> ReferenceSourceDyn for R {
    fn simulate(
        &mut self,
        plant: &Plant<Box<dyn Dynamics>>,
        controller: &mut Law,
        tool: &Tool,
        q0: &[f64],
        dq0: &[f64],
        cfg: &SimConfig,
        faults: &Faults,
        trace: &mut Trace,
        interrupt: &dyn Fn() -> bool,
    ) -> trajscale::Result<()> {
        simulate(plant, controller, self, tool, q0, dq0, cfg, faults, trace, interrupt)
    }
}
