//! The plant's integration over one control period with the torque held: classical RK4, or
//! semi-implicit Euler with the joint damping implicit (MuJoCo's treatment of joint damping in
//! its `Euler` and `implicitfast` integrators); RK4's substeps picked per run from a stability
//! estimate; and the one-line diagnosis of a run that diverges anyway.
//!
//! Stiffness: a joint of effective inertia `I` [kg·m²] with damping `d` [N·m·s/rad] relaxes at
//! the rate `λ = d / I` [1/s]; for the whole plant `λ` is the largest eigenvalue of `M⁻¹·D`, `D`
//! the joint damping. Explicit RK4 is stable for `h·λ < 2.79`; [`Substeps::Auto`] keeps `h·λ ≤
//! RK4_STEP_RATIO` with `λ` at the start pose and at rest (where the smoothed Coulomb term is
//! steepest). Implicit damping is stable at any `h·λ`.

use crate::error::{Error, Result};
use crate::robot::{accelerations, cholesky_solve, Dynamics};

/// Largest `step × damping / inertia` [1] that [`Substeps::Auto`] lets an RK4 step take: 2, 28 %
/// below RK4's stability limit of 2.79 (room for the configuration to raise the ratio over the
/// run). Measured on the Panda circle (smoothed Coulomb friction, ratio 3.1 at one step per
/// period): 2 steps per period are 3e-10 rad from 64, one step 7e-3 rad (unstable at rest).
pub const RK4_STEP_RATIO: f64 = 2.0;

/// Most RK4 steps per control period [`Substeps::Auto`] picks: beyond, a run is refused (it would
/// crawl), the message pointing to the implicit integrator.
pub const MAX_AUTO_SUBSTEPS: usize = 1000;

/// How the plant is integrated between two control samples (`[sim] integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta (4 dynamics passes per step): accurate, explicit.
    #[default]
    Rk4,
    /// Semi-implicit Euler (1 pass per step), the joint damping `D` implicit: `(M + h·D)·Δq̇ =
    /// h·(τ − h(q, q̇))`, `q̇ += Δq̇`, `q += h·q̇`. Stable at any damping, first order.
    ImplicitEuler,
}

/// Integration steps per control period (`[sim] substeps`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Substeps {
    /// Picked per run: RK4 as many as keep `h·λ ≤ RK4_STEP_RATIO` (1 for an undamped or heavy
    /// plant); the implicit integrator 1.
    #[default]
    Auto,
    /// This many (≥ 1).
    Fixed(usize),
}

/// The stiffest mode of the damped plant at `(q, dq)`: `h·λ_max(M⁻¹·D)` [1] for a step `h` [s],
/// `D` the joint damping at `dq`, and the joint that mode moves most (0-based). `None` if `M(q)`
/// is not positive definite. Allocates (once per run, or for the diagnosis of a failed one).
fn stiffest<D: Dynamics + ?Sized>(plant: &D, q: &[f64], dq: &[f64], h: f64) -> Option<(usize, f64)> {
    let n = q.len();
    let mut root = vec![0.0; n];
    plant.joint_damping(dq, &mut root);
    root.iter_mut().for_each(|d| *d = d.max(0.0).sqrt());
    // S = D^½·M⁻¹·D^½: symmetric, positive semi-definite, the eigenvalues of M⁻¹·D.
    let (mut mass, mut s) = (vec![0.0; n * n], vec![0.0; n * n]);
    for j in 0..n {
        let mut column = vec![0.0; n];
        column[j] = 1.0;
        plant.mass_matrix(q, &mut mass);
        if !cholesky_solve(&mut mass, &mut column) {
            return None;
        }
        for i in 0..n {
            s[i * n + j] = root[i] * column[i] * root[j];
        }
    }
    // Power iteration from all ones: 200 products of an n × n matrix, converged for n ≤ 10s.
    let (mut x, mut y, mut lambda) = (vec![1.0 / (n as f64).sqrt(); n], vec![0.0; n], 0.0);
    for _ in 0..200 {
        for i in 0..n {
            y[i] = (0..n).map(|j| s[i * n + j] * x[j]).sum();
        }
        lambda = x.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>();
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm > 0.0) {
            return Some((0, 0.0));
        }
        x.iter_mut().zip(&y).for_each(|(a, b)| *a = b / norm);
    }
    // The mode in joint velocities is D^-½·x; the joint it moves most is where |x_i| / √d_i peaks.
    let joint = (0..n)
        .max_by(|&a, &b| {
            (x[a].abs() * root[b]).partial_cmp(&(x[b].abs() * root[a])).unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(0);
    Some((joint, h * lambda))
}

/// RK4 steps per period of `dt` [s] that keep `h·λ ≤ RK4_STEP_RATIO` for each of `models` at
/// `q0` and at rest (where the smoothed Coulomb term is steepest).
fn rk4_substeps<D: Dynamics>(models: &[&D], q0: &[f64], dt: f64) -> Result<usize> {
    let rest = vec![0.0; q0.len()];
    let mut worst = (0, 0.0);
    for model in models {
        let stiff = stiffest(*model, q0, &rest, dt)
            .ok_or_else(|| Error::invalid("mass_matrix", "the plant's is not positive definite at the start"))?;
        if stiff.1 > worst.1 {
            worst = stiff;
        }
    }
    let k = (worst.1 / RK4_STEP_RATIO).ceil().max(1.0);
    if !(k <= MAX_AUTO_SUBSTEPS as f64) {
        return Err(Error::invalid(
            "sim.substeps",
            format!(
                "RK4 would need {k:.0} steps per period (more than {MAX_AUTO_SUBSTEPS}): joint {} has step × damping / inertia = {:.3e} at rest; set sim.integrator = \"implicit_euler\" (damping implicit, stable at any ratio) or lower the plant's friction",
                worst.0 + 1,
                worst.1
            ),
        ));
    }
    Ok(k as usize)
}

/// The plant's integrator for one run, its buffers sized once (nothing allocated per period).
#[derive(Debug)]
pub(crate) struct Stepper {
    method: Integrator,
    substeps: usize,
    /// The state at the start of the period (for the diagnosis of a divergence).
    q_start: Vec<f64>,
    dq_start: Vec<f64>,
    qk: Vec<f64>,
    vk: Vec<f64>,
    acc: Vec<f64>,
    dq_sum: Vec<f64>,
    ddq_sum: Vec<f64>,
    damping: Vec<f64>,
    mass: Vec<f64>,
}

impl Stepper {
    /// The integrator of `method` with `substeps` resolved for the plant `models` (its model
    /// before and after a change) at `q0`, control period `dt` [s]. Fails if RK4 would need more
    /// than [`MAX_AUTO_SUBSTEPS`] or a mass matrix is not positive definite at `q0`.
    pub(crate) fn new<D: Dynamics>(
        method: Integrator,
        substeps: Substeps,
        models: &[&D],
        q0: &[f64],
        dt: f64,
    ) -> Result<Self> {
        let n = q0.len();
        let substeps = match (substeps, method) {
            (Substeps::Fixed(k), _) => k,
            (Substeps::Auto, Integrator::ImplicitEuler) => 1,
            (Substeps::Auto, Integrator::Rk4) => rk4_substeps(models, q0, dt)?,
        };
        let zeros = vec![0.0; n];
        Ok(Self {
            method,
            substeps,
            q_start: zeros.clone(),
            dq_start: zeros.clone(),
            qk: zeros.clone(),
            vk: zeros.clone(),
            acc: zeros.clone(),
            dq_sum: zeros.clone(),
            ddq_sum: zeros.clone(),
            damping: zeros,
            mass: vec![0.0; n * n],
        })
    }

    /// Advances `(q, dq)` over one control period `dt` [s] from clock time `t` [s] with the
    /// torque `tau` held. Fails, naming the time, the joint, the likely cause and the key to
    /// change, if the state stops being finite or `M` positive definite.
    pub(crate) fn period<D: Dynamics>(
        &mut self,
        plant: &D,
        t: f64,
        dt: f64,
        q: &mut [f64],
        dq: &mut [f64],
        tau: &[f64],
    ) -> Result<()> {
        self.q_start.copy_from_slice(q);
        self.dq_start.copy_from_slice(dq);
        let h = dt / self.substeps as f64;
        let mut fine = true;
        for _ in 0..self.substeps {
            fine = match self.method {
                Integrator::Rk4 => self.rk4(plant, h, q, dq, tau),
                Integrator::ImplicitEuler => self.implicit_euler(plant, h, q, dq, tau),
            };
            if !fine {
                break;
            }
        }
        if fine && q.iter().chain(dq.iter()).all(|v| v.is_finite()) {
            return Ok(());
        }
        Err(self.diagnosis(plant, t, h))
    }

    /// Classical RK4 step of length `h` [s].
    fn rk4<D: Dynamics>(&mut self, plant: &D, h: f64, q: &mut [f64], dq: &mut [f64], tau: &[f64]) -> bool {
        let n = q.len();
        self.dq_sum.fill(0.0);
        self.ddq_sum.fill(0.0);
        for (stage, (weight, advance)) in [(1.0, 0.0), (2.0, 0.5), (2.0, 0.5), (1.0, 1.0)].into_iter().enumerate() {
            // Stage state: x + advance·h·k_{previous} (k in vk/acc from the previous stage).
            for i in 0..n {
                let (dq_prev, ddq_prev) = if stage == 0 { (0.0, 0.0) } else { (self.vk[i], self.acc[i]) };
                self.qk[i] = q[i] + advance * h * dq_prev;
                self.vk[i] = dq[i] + advance * h * ddq_prev;
            }
            if !accelerations(plant, &self.qk, &self.vk, tau, &mut self.mass, &mut self.acc) {
                return false;
            }
            for i in 0..n {
                self.dq_sum[i] += weight * self.vk[i];
                self.ddq_sum[i] += weight * self.acc[i];
            }
        }
        for i in 0..n {
            q[i] += h / 6.0 * self.dq_sum[i];
            dq[i] += h / 6.0 * self.ddq_sum[i];
        }
        true
    }

    /// Semi-implicit Euler step of length `h` [s], the joint damping linearised at `dq`.
    fn implicit_euler<D: Dynamics>(&mut self, plant: &D, h: f64, q: &mut [f64], dq: &mut [f64], tau: &[f64]) -> bool {
        let n = q.len();
        plant.mass_and_bias(q, dq, &mut self.mass, &mut self.acc);
        plant.joint_damping(dq, &mut self.damping);
        for (i, (a, t)) in self.acc.iter_mut().zip(tau).enumerate() {
            *a = t - *a;
            self.mass[i * n + i] += h * self.damping[i];
        }
        // acc = (M + h·D)⁻¹·(τ − h): the acceleration over the step.
        if !cholesky_solve(&mut self.mass, &mut self.acc) {
            return false;
        }
        for i in 0..n {
            dq[i] += h * self.acc[i];
            q[i] += h * dq[i];
        }
        true
    }

    /// The error of a period that diverged, from its start state (cold: once per failed run).
    #[cold]
    fn diagnosis<D: Dynamics>(&mut self, plant: &D, t: f64, h: f64) -> Error {
        let stiff = stiffest(plant, &self.q_start, &self.dq_start, h);
        let at = format!("the plant diverged at t = {t:.4} s");
        match (self.method, stiff) {
            (Integrator::Rk4, Some((j, r))) if r > 2.0 => Error::invalid("sim.substeps", format!(
                "{at}, joint {}: its step × damping / inertia is {r:.2} (RK4 is stable below 2.8), friction too stiff for {} RK4 step(s) per period; raise sim.substeps, or set it to \"auto\", or sim.integrator = \"implicit_euler\"",
                j + 1,
                self.substeps
            )),
            _ => {
                let fastest = self.dq_start.iter().map(|v| v.abs()).enumerate().fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
                Error::invalid("sim.dt", format!(
                    "{at}, joint {} (moving at {:.3e} rad/s or m/s): not stiff friction (step × damping / inertia ≤ 2); check the robot's inertias and the plant's payload, or lower sim.dt",
                    fastest.0 + 1,
                    fastest.1
                ))
            }
        }
    }
}
