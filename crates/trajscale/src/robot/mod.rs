//! Robot dynamics: the [`Dynamics`] trait, checked inverse/forward dynamics, the paper's robot,
//! URDF multibodies and plant effects.
//!
//! Joint-space quantities use each joint's own unit: positions [m] or [rad], velocities
//! [m/s] or [rad/s], accelerations [m/s²] or [rad/s²], generalized forces [N] or [N·m].

mod magnitudes;
pub mod multibody;
mod plant_effects;
mod positioning_tool;

pub use magnitudes::{MAX_EFFORT, MAX_INERTIA, MAX_LENGTH, MAX_MASS, MAX_STATE};
pub use multibody::{FrameId, FramePoint, JointDynamics, JointKind, Multibody, UrdfOptions, Warning};
pub use plant_effects::{PlantEffects, PlantEffectsConfig};
pub use positioning_tool::{constants, ArmCom, JointState, PositioningTool};

use crate::error::{check_len, Error, Result};
use magnitudes::{check_magnitude, check_result};

/// Rigid-body dynamics `τ = M(q)·q̈ + h(q, q̇)` of a manipulator.
///
/// The methods are unchecked hot-path calls: every slice must have the documented length
/// (they may panic otherwise) and they must allocate nothing. Use [`inverse_dynamics`] and
/// [`forward_dynamics`] for checked calls.
pub trait Dynamics {
    /// Number of joints.
    fn dof(&self) -> usize;

    /// Writes the joint-space mass matrix `M(q)` row-major into `out` (`len = dof²`)
    /// [kg, kg·m or kg·m² per entry]; `q` has `len = dof`.
    fn mass_matrix(&self, q: &[f64], out: &mut [f64]);

    /// Writes the bias `h(q, q̇) = C(q, q̇)·q̇ + g(q) + f_gs(q, q̇) + f_fric(q̇)` (everything but
    /// `M·q̈`) [N or N·m] into `out` (`len = dof`).
    fn bias(&self, q: &[f64], dq: &[f64], out: &mut [f64]);

    /// Writes `M(q)` and `h(q, q̇)` together (models that share work between them override it).
    fn mass_and_bias(&self, q: &[f64], dq: &[f64], mass: &mut [f64], bias: &mut [f64]) {
        self.mass_matrix(q, mass);
        self.bias(q, dq, bias);
    }

    /// Writes the velocity-independent part of the bias, `h(q, 0)` (gravity and static spring
    /// forces) [N or N·m], into `out` (`len = dof`).
    fn gravity(&self, q: &[f64], out: &mut [f64]);

    /// Writes the part of the bias linear in `q̇` (damping and viscous friction) [N or N·m] into
    /// `out` (`len = dof`), so that `h(q, q̇) = quadratic(q̇) + velocity_linear(q, q̇) + h(q, 0)`.
    ///
    /// The default is the odd part `(h(q, q̇) − h(q, −q̇)) / 2`, exact when the bias has only
    /// constant, linear and quadratic terms in `q̇`. The default allocates two `dof` buffers;
    /// models used on a hot path override it (every model of this crate does).
    fn velocity_linear(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
        let minus: Vec<f64> = dq.iter().map(|v| -v).collect();
        let mut h_minus = vec![0.0; dq.len()];
        self.bias(q, dq, out);
        self.bias(q, &minus, &mut h_minus);
        for (o, hm) in out.iter_mut().zip(&h_minus) {
            *o = 0.5 * (*o - hm);
        }
    }

    /// Inverse dynamics: writes `τ = M(q)·q̈ + h(q, q̇)` [N or N·m] into `tau`; `mass` is scratch
    /// (`len = dof²`), the others `len = dof`. The default forms `M` and `h` (`τ_i = h_i + Σ_j
    /// M_ij·q̈_j`, in that order); a multibody runs RNEA (no matrix).
    fn torque(&self, q: &[f64], dq: &[f64], ddq: &[f64], mass: &mut [f64], tau: &mut [f64]) {
        self.mass_and_bias(q, dq, mass, tau);
        let n = tau.len();
        for (i, t) in tau.iter_mut().enumerate() {
            for (m, a) in mass[i * n..(i + 1) * n].iter().zip(ddq) {
                *t += m * a;
            }
        }
    }

    /// Forward dynamics with a diagonal added to the mass matrix: solves `(M(q) + diag(shift))·q̈
    /// = τ − h(q, q̇)` for `q̈` [rad/s² or m/s²] into `ddq`; `shift` [kg·m² or kg] (≥ 0) is an
    /// implicit step's `h·γ·D` (zeros: plain forward dynamics). `tau` and `shift` are scratch the
    /// model may overwrite; `mass` is scratch (`len = dof²`), the others `len = dof`. False if the
    /// matrix is not positive definite. The default solves `M + diag(shift)` by Cholesky; a
    /// multibody runs the articulated-body algorithm (no matrix).
    fn shifted_accelerations(
        &self,
        q: &[f64],
        dq: &[f64],
        tau: &mut [f64],
        shift: &mut [f64],
        mass: &mut [f64],
        ddq: &mut [f64],
    ) -> bool {
        self.mass_and_bias(q, dq, mass, ddq);
        let n = ddq.len();
        for (i, (a, t)) in ddq.iter_mut().zip(tau.iter()).enumerate() {
            *a = t - *a;
            mass[i * n + i] += shift[i];
        }
        cholesky_solve(mass, ddq)
    }

    /// Writes the joint-local damping `d_i = ∂h_i/∂q̇_i` at `dq` [N·m·s/rad or N·s/m] into `out`
    /// (`len = dof`): viscous friction and the smoothed Coulomb term's slope, what the simulated
    /// plant integrates implicitly or bounds its step by (`crate::sim`). Default: none (zeros).
    fn joint_damping(&self, dq: &[f64], out: &mut [f64]) {
        let _ = dq;
        out.fill(0.0);
    }
}

/// `Dynamics` for references and boxes of a model, so that other robots plug in as
/// `&D` or `Box<dyn Dynamics>`.
macro_rules! forward_dynamics {
    ($($wrapper:ty),*) => {$(
        impl<D: Dynamics + ?Sized> Dynamics for $wrapper {
            fn dof(&self) -> usize {
                (**self).dof()
            }
            fn mass_matrix(&self, q: &[f64], out: &mut [f64]) {
                (**self).mass_matrix(q, out)
            }
            fn bias(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
                (**self).bias(q, dq, out)
            }
            fn mass_and_bias(&self, q: &[f64], dq: &[f64], mass: &mut [f64], bias: &mut [f64]) {
                (**self).mass_and_bias(q, dq, mass, bias)
            }
            fn gravity(&self, q: &[f64], out: &mut [f64]) {
                (**self).gravity(q, out)
            }
            fn velocity_linear(&self, q: &[f64], dq: &[f64], out: &mut [f64]) {
                (**self).velocity_linear(q, dq, out)
            }
            fn joint_damping(&self, dq: &[f64], out: &mut [f64]) {
                (**self).joint_damping(dq, out)
            }
            fn torque(&self, q: &[f64], dq: &[f64], ddq: &[f64], mass: &mut [f64], tau: &mut [f64]) {
                (**self).torque(q, dq, ddq, mass, tau)
            }
            fn shifted_accelerations(
                &self,
                q: &[f64],
                dq: &[f64],
                tau: &mut [f64],
                shift: &mut [f64],
                mass: &mut [f64],
                ddq: &mut [f64],
            ) -> bool {
                (**self).shifted_accelerations(q, dq, tau, shift, mass, ddq)
            }
        }
    )*};
}

forward_dynamics!(&D, Box<D>);

/// Inverse dynamics `τ = M(q)·q̈ + h(q, q̇)`: writes the generalized forces [N or N·m] into `tau`.
/// Every slice has `len = dof`. Allocates the `dof²` mass matrix (hot loops own their buffers
/// and call the [`Dynamics`] methods; [`Multibody::inverse_dynamics`] allocates nothing).
pub fn inverse_dynamics<D: Dynamics + ?Sized>(
    model: &D,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    tau: &mut [f64],
) -> Result<()> {
    let n = check_state(model, q, dq)?;
    check_len("ddq", n, ddq.len())?;
    check_len("tau", n, tau.len())?;
    check_magnitude("ddq", ddq, MAX_EFFORT)?;
    let mut m = vec![0.0; n * n];
    model.mass_matrix(q, &mut m);
    model.bias(q, dq, tau);
    for (i, t) in tau.iter_mut().enumerate() {
        *t += dot_n(&m[i * n..(i + 1) * n], ddq);
    }
    check_result("tau", tau)
}

/// Forward dynamics: solves `M(q)·q̈ = τ − h(q, q̇)` for the accelerations [m/s² or rad/s²]
/// written into `ddq`, by a Cholesky factorization. Every slice has `len = dof`. Fails with
/// [`Error::InvalidConfig`] (`mass_matrix`) if `M(q)` is not positive definite. Allocates the
/// `dof²` mass matrix (hot loops call [`accelerations`] with their own).
pub fn forward_dynamics<D: Dynamics + ?Sized>(
    model: &D,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
    ddq: &mut [f64],
) -> Result<()> {
    let n = check_state(model, q, dq)?;
    check_len("tau", n, tau.len())?;
    check_len("ddq", n, ddq.len())?;
    check_magnitude("tau", tau, MAX_EFFORT)?;
    let mut m = vec![0.0; n * n];
    if accelerations(model, q, dq, tau, &mut m, ddq) {
        check_result("ddq", ddq)
    } else {
        Err(Error::invalid("mass_matrix", "not positive definite"))
    }
}

/// The unchecked core of [`forward_dynamics`] for hot loops that own their buffers: `mass` is
/// scratch (`len = dof²`), the others `len = dof` (it may panic otherwise). False if `M(q)` is
/// not positive definite. Allocates nothing (if the model's methods allocate nothing).
pub fn accelerations<D: Dynamics + ?Sized>(
    model: &D,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
    mass: &mut [f64],
    ddq: &mut [f64],
) -> bool {
    model.mass_and_bias(q, dq, mass, ddq);
    for (a, t) in ddq.iter_mut().zip(tau) {
        *a = t - *a;
    }
    cholesky_solve(mass, ddq)
}

/// Splits the torque along a path into `τ(c) = c²·τ_a + c·τ_v + τ_0` for a constant time-scaling
/// rate `c`, where `dq`, `ddq` are the path derivatives `θ'(s)`, `θ''(s)` at `q = θ(s)`:
/// `τ_a = M·θ'' + C(θ, θ')·θ'` (inertial and velocity-squared part), `τ_v` the velocity-linear
/// part at `θ'`, `τ_0 = h(θ, 0)` (static part). Each in [N or N·m], every slice `len = dof`.
pub fn torque_coefficients<D: Dynamics + ?Sized>(
    model: &D,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    tau_a: &mut [f64],
    tau_v: &mut [f64],
    tau_0: &mut [f64],
) -> Result<()> {
    let n = check_state(model, q, dq)?;
    check_len("tau_v", n, tau_v.len())?;
    check_len("tau_0", n, tau_0.len())?;
    inverse_dynamics(model, q, dq, ddq, tau_a)?;
    model.velocity_linear(q, dq, tau_v);
    model.gravity(q, tau_0);
    for ((a, v), g) in tau_a.iter_mut().zip(tau_v.iter()).zip(tau_0.iter()) {
        *a -= v + g;
    }
    Ok(())
}

/// Checks the lengths and finiteness of `q`, `dq`; returns `dof`.
fn check_state<D: Dynamics + ?Sized>(model: &D, q: &[f64], dq: &[f64]) -> Result<usize> {
    let n = model.dof();
    check_len("q", n, q.len())?;
    check_len("dq", n, dq.len())?;
    check_magnitude("q", q, MAX_STATE)?;
    check_magnitude("dq", dq, MAX_STATE)?;
    Ok(n)
}

/// `Σ a_i·b_i` over the shorter of the two slices.
pub(crate) fn dot_n(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Cramer's rule for a symmetric positive definite 2×2 `A` (the common case, no factorization).
fn solve_2x2(a: &[f64], b: &mut [f64]) -> bool {
    let det = a[0] * a[3] - a[1] * a[1];
    if !(a[0] > 0.0 && det > 0.0) {
        return false;
    }
    let (b0, b1) = (b[0], b[1]);
    b[0] = (a[3] * b0 - a[1] * b1) / det;
    b[1] = (a[0] * b1 - a[1] * b0) / det;
    true
}

/// Solves `A·x = b` in place for a symmetric positive definite `A` (row-major `n × n`, its lower
/// triangle overwritten by the Cholesky factor; a 2×2 `A` is solved by Cramer's rule and kept);
/// `b` becomes `x`. False if `A` is not SPD.
pub(crate) fn cholesky_solve(a: &mut [f64], b: &mut [f64]) -> bool {
    let n = b.len();
    if n == 2 {
        return solve_2x2(a, b);
    }
    if !cholesky_factor(a, n) {
        return false;
    }
    cholesky_substitute(a, b);
    true
}

/// The Cholesky factor `L` (`A = L·Lᵀ`) of a symmetric positive definite `A` (row-major `n × n`)
/// in place in its lower triangle; false if `A` is not SPD.
pub(crate) fn cholesky_factor(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let d = a[j * n + j] - dot_n(&a[j * n..j * n + j], &a[j * n..j * n + j]);
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let s = a[i * n + j] - dot_n(&a[i * n..i * n + j], &a[j * n..j * n + j]);
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Solves `L·Lᵀ·x = b` in place for the factor `l` of [`cholesky_factor`] (`n = b.len()`): `b`
/// becomes `x`. One factor serves many right-hand sides.
pub(crate) fn cholesky_substitute(l: &[f64], b: &mut [f64]) {
    let n = b.len();
    for i in 0..n {
        b[i] = (b[i] - dot_n(&l[i * n..i * n + i], &b[..i])) / l[i * n + i];
    }
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| l[k * n + i] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}
