//! The plant's integration over one control period with the torque held: classical RK4, the
//! Rosenbrock–W methods ROS34PW2 and ROS2 or semi-implicit Euler with the joint damping implicit
//! (the last as MuJoCo's `Euler` and `implicitfast` treat joint damping); RK4's substeps picked
//! per run from a stability estimate; and the one-line diagnosis of a run that diverges anyway.
//!
//! Stiffness: a joint of effective inertia `I` [kg·m²] with damping `d` [N·m·s/rad] relaxes at
//! the rate `λ = d / I` [1/s]; for the whole plant `λ` is the largest eigenvalue of `M⁻¹·D`, `D`
//! the joint damping. Explicit RK4 is stable for `h·λ < 2.79`; [`Substeps::Auto`] keeps `h·λ ≤
//! RK4_STEP_RATIO` with `λ` at the start pose and at rest (where the smoothed Coulomb term is
//! steepest). Implicit damping is stable at any `h·λ`.

use crate::error::{Error, Result};
use crate::robot::{cholesky_solve, Dynamics};

/// Largest `step × damping / inertia` [1] that [`Substeps::Auto`] lets an RK4 step take: 2, 28 %
/// below RK4's stability limit of 2.79 (room for the configuration to raise the ratio over the
/// run). Measured on the Panda circle (smoothed Coulomb friction, ratio 3.1 at one step per
/// period): 2 steps per period are 3e-10 rad from 64, one step 7e-3 rad (unstable at rest).
pub const RK4_STEP_RATIO: f64 = 2.0;

/// Where the diagnosis of a divergence turns from where (time, joint) to why: a caller that knows
/// more of the setup (the scenario's controller and payload) replaces what follows.
pub const DIVERGED_CAUSE: &str = "; likely cause: ";

/// Most RK4 steps per control period [`Substeps::Auto`] picks: beyond, a run is refused (it would
/// crawl), the message pointing to the implicit integrator.
pub const MAX_AUTO_SUBSTEPS: usize = 1000;

/// How the plant is integrated between two control samples (`[sim] integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Picked per run: [`Integrator::Ros34pw2`] for a plant with joint damping at rest
    /// (friction, whose stiffness RK4 must resolve with small steps), else [`Integrator::Rk4`]
    /// (a rigid plant, e.g. the paper's robot: RK4's traces as before).
    #[default]
    Auto,
    /// Classical fourth-order Runge–Kutta (4 dynamics passes per step): accurate, explicit.
    Rk4,
    /// Semi-implicit Euler (1 pass per step), the joint damping `D` implicit: `(M + h·D)·Δq̇ =
    /// h·(τ − h(q, q̇))`, `q̇ += Δq̇`, `q += h·q̇`. Stable at any damping, first order.
    ImplicitEuler,
    /// The Rosenbrock–W method ROS34PW2 (4 stages, third order for any Jacobian, L-stable, an
    /// embedded second-order solution): 4 dynamics passes per step. The Rosenbrock methods take
    /// the joint damping's Jacobian, `−M⁻¹·D`: each stage is one forward-dynamics pass of
    /// `M + h·γ·D` (the damping implicit, stable at any damping). With `substeps = "auto"` the
    /// step is chosen by the embedded error estimate ([`ROSENBROCK_TOLERANCE`]), subdividing a
    /// period only where the motion needs it (a velocity reversal through the Coulomb term's band).
    Ros34pw2,
    /// The Rosenbrock–W method ROS2 (2 stages, second order for any Jacobian, L-stable, an
    /// embedded first-order solution): 2 passes per step, the fast choice at `substeps = 1`
    /// (about 3e-6 rad from the converged trace on the Panda circle). Its first-order estimate
    /// makes `substeps = "auto"` cut more steps than ROS34PW2's (6.3 passes per period there).
    Ros2,
}

/// Local error per Rosenbrock step that `substeps = "auto"` accepts: `(position [rad or m],
/// velocity [rad/s or m/s])`, the embedded estimate's largest joint component against each.
/// Measured (docs/performance.md): a light link's Coulomb reversals within 4e-7 rad of a fine
/// reference over 2 s, the Panda circle within 2e-8 rad of converged RK4 at 1.03 steps per
/// period; the velocity bound is the one that acts (3 times tighter takes the Panda to 1.37).
pub const ROSENBROCK_TOLERANCE: (f64, f64) = (3e-8, 3e-6);

/// Fewest steps a period is cut into by the error control: below `dt / MAX_ADAPTIVE_SUBSTEPS` a
/// step is accepted whatever its estimate (bounded work per period).
pub const MAX_ADAPTIVE_SUBSTEPS: usize = 1000;

/// A Rosenbrock–W method's coefficients in Hairer & Wanner's form (at most 4 stages): stage `i`
/// solves `(I − h·γ·J)·k_i = h·f(x + Σ a_ij·k_j) + h·J·Σ γ_ij·k_j`, `x⁺ = x + Σ b_i·k_i`, the
/// embedded solution (order `embedded`) `x + Σ b̂_i·k_i`; `g` holds `γ_ij` below the diagonal.
#[derive(Debug)]
struct Tableau {
    stages: usize,
    gamma: f64,
    a: [[f64; 3]; 4],
    g: [[f64; 3]; 4],
    b: [f64; 4],
    b_hat: [f64; 4],
    /// The embedded solution's order (the step controller's exponent is `1 / (embedded + 1)`).
    embedded: i32,
}

/// ROS2 (Verwer, Spee, Blom & Hundsdorfer, SIAM J. Sci. Comput. 20, 1999; PETSc's `TSROSW2P`):
/// 2 stages, second order for any Jacobian, L-stable, `γ = 1 + 1/√2`; the embedded solution
/// `x + k_1` is first order.
const ROS2: Tableau = Tableau {
    stages: 2,
    gamma: 1.0 + std::f64::consts::FRAC_1_SQRT_2,
    a: [[0.0; 3], [1.0, 0.0, 0.0], [0.0; 3], [0.0; 3]],
    g: [[0.0; 3], [-2.0 * (1.0 + std::f64::consts::FRAC_1_SQRT_2), 0.0, 0.0], [0.0; 3], [0.0; 3]],
    b: [0.5, 0.5, 0.0, 0.0],
    b_hat: [1.0, 0.0, 0.0, 0.0],
    embedded: 1,
};

/// ROS34PW2 (Rang & Angermann, BIT 45, 2005; PETSc's `TSROSWRA34PW2`): 4 stages, third order for
/// any Jacobian, L-stable, an embedded second-order solution.
const ROS34PW2: Tableau = Tableau {
    stages: 4,
    gamma: 4.3586652150845900e-1,
    a: [
        [0.0, 0.0, 0.0],
        [8.7173304301691801e-1, 0.0, 0.0],
        [8.4457060015369423e-1, -1.1299064236484185e-1, 0.0],
        [0.0, 0.0, 1.0],
    ],
    g: [
        [0.0, 0.0, 0.0],
        [-8.7173304301691801e-1, 0.0, 0.0],
        [-9.0338057013044082e-1, 5.4180672388095326e-2, 0.0],
        [2.4212380706095346e-1, -1.2232505839045147, 5.4526025533510214e-1],
    ],
    b: [2.4212380706095346e-1, -1.2232505839045147, 1.5452602553351020, 4.3586652150845900e-1],
    b_hat: [3.7810903145819369e-1, -9.6042292212423178e-2, 0.5, 2.1793326075422950e-1],
    embedded: 2,
};

impl Integrator {
    /// The Rosenbrock–W method's coefficients, `None` for RK4 and implicit Euler.
    fn tableau(self) -> Option<&'static Tableau> {
        match self {
            Integrator::Ros2 => Some(&ROS2),
            Integrator::Ros34pw2 => Some(&ROS34PW2),
            _ => None,
        }
    }
}

/// Integration steps per control period (`[sim] substeps`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Substeps {
    /// Picked per run: RK4 as many as keep `h·λ ≤ RK4_STEP_RATIO` (1 for an undamped or heavy
    /// plant); Rosenbrock by its error estimate, per step; implicit Euler 1.
    #[default]
    Auto,
    /// This many (≥ 1), equal.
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

/// Whether a plant has joint damping at rest (viscous friction or a smoothed Coulomb term).
fn damped_at_rest<D: Dynamics>(model: &D, n: usize) -> bool {
    let mut damping = vec![0.0; n];
    model.joint_damping(&vec![0.0; n], &mut damping);
    damping.iter().any(|d| *d > 0.0)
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
                "RK4 would need {k:.0} steps per period (more than {MAX_AUTO_SUBSTEPS}): joint {} has step × damping / inertia = {:.3e} at rest; set sim.integrator = \"ros34pw2\" or \"implicit_euler\" (damping implicit, stable at any ratio) or lower plant.friction",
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
    /// Steps per period; 0 for Rosenbrock's error control.
    substeps: usize,
    /// The error control's next step [s] (carried from one period to the next).
    h_next: f64,
    /// The state at the start of the period (for the diagnosis of a divergence).
    q_start: Vec<f64>,
    dq_start: Vec<f64>,
    qk: Vec<f64>,
    vk: Vec<f64>,
    acc: Vec<f64>,
    dq_sum: Vec<f64>,
    ddq_sum: Vec<f64>,
    damping: Vec<f64>,
    torque: Vec<f64>,
    shift: Vec<f64>,
    mass: Vec<f64>,
    /// Rosenbrock's stage increments (`STAGES × dof`, in `q` and `q̇`) and its trial state.
    kq: Vec<f64>,
    kv: Vec<f64>,
    q_try: Vec<f64>,
    dq_try: Vec<f64>,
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
        let method = match method {
            Integrator::Auto if models.iter().any(|m| damped_at_rest(*m, n)) => Integrator::Ros34pw2,
            Integrator::Auto => Integrator::Rk4,
            other => other,
        };
        let substeps = match (substeps, method) {
            (Substeps::Fixed(k), _) => k,
            (Substeps::Auto, Integrator::Rk4) => rk4_substeps(models, q0, dt)?,
            (Substeps::Auto, Integrator::ImplicitEuler) => 1,
            (Substeps::Auto, _) => 0,
        };
        let zeros = vec![0.0; n];
        let stages = vec![0.0; 4 * n];
        Ok(Self {
            method,
            substeps,
            h_next: dt,
            q_start: zeros.clone(),
            dq_start: zeros.clone(),
            qk: zeros.clone(),
            vk: zeros.clone(),
            acc: zeros.clone(),
            dq_sum: zeros.clone(),
            ddq_sum: zeros.clone(),
            damping: zeros.clone(),
            torque: zeros.clone(),
            shift: zeros.clone(),
            mass: vec![0.0; n * n],
            kq: stages.clone(),
            kv: stages,
            q_try: zeros.clone(),
            dq_try: zeros,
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
        if self.substeps == 0 {
            return match self.adaptive(plant, dt, q, dq, tau) {
                Some(_) if q.iter().chain(dq.iter()).all(|v| v.is_finite()) => Ok(()),
                h => Err(self.diagnosis(plant, t, h.unwrap_or(dt))),
            };
        }
        let h = dt / self.substeps as f64;
        let mut fine = true;
        for _ in 0..self.substeps {
            fine = match self.method {
                Integrator::Rk4 | Integrator::Auto => self.rk4(plant, h, q, dq, tau),
                Integrator::ImplicitEuler => self.implicit_euler(plant, h, q, dq, tau),
                _ => self.rosenbrock(plant, h, q, dq, tau).is_some() && self.accept(q, dq),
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

    /// Rosenbrock steps over the period `dt` [s], each chosen by the error estimate; the
    /// smallest step taken [s], or `None` if a mass matrix was not positive definite.
    fn adaptive<D: Dynamics>(&mut self, plant: &D, dt: f64, q: &mut [f64], dq: &mut [f64], tau: &[f64]) -> Option<f64> {
        let h_min = dt / MAX_ADAPTIVE_SUBSTEPS as f64;
        let embedded = self.method.tableau().map_or(ROS34PW2.embedded, |t| t.embedded);
        let exponent = -1.0 / (embedded + 1) as f64;
        let (mut done, mut h, mut smallest) = (0.0, self.h_next.min(dt), dt);
        loop {
            // The last step ends the period exactly (one slightly longer rather than a sliver).
            let last = done + h * 1.01 >= dt;
            let step = if last { dt - done } else { h };
            let err = self.rosenbrock(plant, step, q, dq, tau)?;
            if err.is_nan() {
                // A non-finite state: taken, so that the period's check names the divergence.
                self.accept(q, dq);
                return Some(step);
            }
            // The usual controller: h·0.9·err^(-1/(p̂+1)) for an embedded order p̂, within [0.2, 4].
            let factor = (0.9 * err.powf(exponent)).clamp(0.2, 4.0);
            if err <= 1.0 || step <= h_min {
                self.accept(q, dq);
                smallest = smallest.min(step);
                done += step;
                h = (step * factor).clamp(h_min, dt);
                if last {
                    self.h_next = h;
                    return Some(smallest);
                }
            } else {
                h = (step * factor).max(h_min);
            }
        }
    }

    /// Takes the Rosenbrock trial state.
    fn accept(&mut self, q: &mut [f64], dq: &mut [f64]) -> bool {
        q.copy_from_slice(&self.q_try);
        dq.copy_from_slice(&self.dq_try);
        true
    }

    /// One step of the run's Rosenbrock method of length `h` [s] from `(q, dq)` into the trial
    /// state; its error estimate against [`ROSENBROCK_TOLERANCE`] (≤ 1: within), `None` if a mass
    /// matrix was not positive definite.
    fn rosenbrock<D: Dynamics>(&mut self, plant: &D, h: f64, q: &[f64], dq: &[f64], tau: &[f64]) -> Option<f64> {
        // Each tableau a constant here, so that its coefficients and stage count fold into the
        // loops (as fast as the code written for ROS34PW2 alone).
        match self.method {
            Integrator::Ros2 => self.rosenbrock_step(&ROS2, plant, h, q, dq, tau),
            _ => self.rosenbrock_step(&ROS34PW2, plant, h, q, dq, tau),
        }
    }

    /// [`Stepper::rosenbrock`] with the coefficients `t`. The Jacobian is `J = [[0, 1], [0, −M⁻¹·D]]` in `(q, q̇)` (exact in its
    /// position rows, the damping's in its velocity rows; `M` at each stage's `q`, which keeps each
    /// stage one pass): the velocity stages solve `(M + h·γ·D)·k_i = h·(τ − D·Σ γ_ij·k_j −
    /// h(q_i, q̇_i))`, one shifted forward-dynamics pass each, and the position stages are
    /// `k_i = h·(q̇_i + γ·k_i' + Σ γ_ij·k_j')` (`k'` the velocity stages). Leaving the position rows
    /// out is 24 times less accurate on the Panda circle at one step per period (1.2e-6 rad).
    #[inline(always)]
    fn rosenbrock_step<D: Dynamics>(
        &mut self,
        t: &Tableau,
        plant: &D,
        h: f64,
        q: &[f64],
        dq: &[f64],
        tau: &[f64],
    ) -> Option<f64> {
        let (a, gij, b, b_hat, gamma) = (&t.a, &t.g, &t.b, &t.b_hat, t.gamma);
        let n = q.len();
        plant.joint_damping(dq, &mut self.damping);
        for i in 0..t.stages {
            for j in 0..n {
                let (mut qi, mut vi, mut g) = (q[j], dq[j], 0.0);
                for l in 0..i {
                    qi += a[i][l] * self.kq[l * n + j];
                    vi += a[i][l] * self.kv[l * n + j];
                    g += gij[i][l] * self.kv[l * n + j];
                }
                self.qk[j] = qi;
                self.vk[j] = vi;
                self.torque[j] = tau[j] - self.damping[j] * g;
                self.shift[j] = h * gamma * self.damping[j];
            }
            let (qk, vk) = (&self.qk, &self.vk);
            if !plant.shifted_accelerations(qk, vk, &mut self.torque, &mut self.shift, &mut self.mass, &mut self.acc) {
                return None;
            }
            for j in 0..n {
                self.kv[i * n + j] = h * self.acc[j];
                let g: f64 = (0..i).map(|l| gij[i][l] * self.kv[l * n + j]).sum();
                self.kq[i * n + j] = h * (self.vk[j] + gamma * self.kv[i * n + j] + g);
            }
        }
        let (tol_q, tol_v) = ROSENBROCK_TOLERANCE;
        let mut err = 0.0f64;
        for j in 0..n {
            let (mut step_q, mut step_v, mut err_q, mut err_v) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..t.stages {
                let (kq, kv) = (self.kq[i * n + j], self.kv[i * n + j]);
                step_q += b[i] * kq;
                step_v += b[i] * kv;
                err_q += (b[i] - b_hat[i]) * kq;
                err_v += (b[i] - b_hat[i]) * kv;
            }
            self.q_try[j] = q[j] + step_q;
            self.dq_try[j] = dq[j] + step_v;
            // NaN propagates (f64::max would drop it): a non-finite stage is never "within".
            let e = (err_q.abs() / tol_q).max(err_v.abs() / tol_v);
            err = if e.is_nan() { f64::NAN } else { err.max(e) };
        }
        Some(err)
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
            self.torque.copy_from_slice(tau);
            self.shift.fill(0.0);
            let (qk, vk) = (&self.qk, &self.vk);
            if !plant.shifted_accelerations(qk, vk, &mut self.torque, &mut self.shift, &mut self.mass, &mut self.acc) {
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
        plant.joint_damping(dq, &mut self.damping);
        self.torque.copy_from_slice(tau);
        for (s, d) in self.shift.iter_mut().zip(&self.damping) {
            *s = h * d;
        }
        // acc = (M + h·D)⁻¹·(τ − h): the acceleration over the step.
        if !plant.shifted_accelerations(q, dq, &mut self.torque, &mut self.shift, &mut self.mass, &mut self.acc) {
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
                "{at}, joint {}{DIVERGED_CAUSE}its step × damping / inertia is {r:.2} (RK4 is stable below 2.8), friction too stiff for {} RK4 step(s) per period; raise sim.substeps, or set it to \"auto\", or set sim.integrator = \"ros34pw2\" or \"implicit_euler\" (damping implicit), or lower plant.friction",
                j + 1,
                self.substeps
            )),
            _ => {
                let fastest = self.dq_start.iter().map(|v| v.abs()).enumerate().fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
                Error::invalid("sim.dt", format!(
                    "{at}, joint {} (moving at {:.3e} rad/s or m/s){DIVERGED_CAUSE}not stiff friction (step × damping / inertia ≤ 2): the sampled control loop (a derivative gain × sim.dt above 2) or an ill-conditioned inertia (a payload far heavier than the arm); lower sim.dt",
                    fastest.0 + 1,
                    fastest.1
                ))
            }
        }
    }
}
