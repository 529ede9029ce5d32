//! The paper's task: the arm CoM runs once around a circle, its angle a rest-to-rest quintic; and
//! the spec's controller settings.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};

use crate::controller::PidConfig;
use crate::error::{check_positive, Error, Result};
use crate::path::PiecewisePath;
use crate::robot::{constants::TORQUE_LIMITS, JointState, PositioningTool};

/// The spec's controller for the positioning tool: `ω = 10` rad/s (`K_d = 30`, `K_p = 300`,
/// `K_i = 1000`), limits `[250 N, 12 N·m]`.
pub fn paper_controller_config() -> PidConfig {
    PidConfig::triple_pole(10.0, &TORQUE_LIMITS).expect("the paper's gains are valid")
}

/// A task-space point `[x, y]` [m] with its velocity [m/s] and acceleration [m/s²].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ComState {
    /// Position [m].
    pub p: [f64; 2],
    /// Velocity [m/s].
    pub dp: [f64; 2],
    /// Acceleration [m/s²].
    pub ddp: [f64; 2],
}

/// The joint path sampled at `s.len()` times, ready for [`PiecewisePath::sampled`] with
/// `dof = 2` (each of `q`, `dq`, `ddq` row-major, `s.len() × 2`).
#[derive(Debug, Clone, PartialEq)]
pub struct JointSamples {
    /// Original times [s], uniform over `[0, T_orig]`.
    pub s: Vec<f64>,
    /// Positions `[q1 (m), q2 (rad)]` per sample.
    pub q: Vec<f64>,
    /// Velocities `[m/s, rad/s]` per sample.
    pub dq: Vec<f64>,
    /// Accelerations `[m/s², rad/s²]` per sample.
    pub ddq: Vec<f64>,
}

/// Geometry and timing of the paper's circle task and the robot's start state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTask {
    /// Circle centre [m].
    pub centre: [f64; 2],
    /// Circle radius `R` [m] (also the error metric's scale).
    pub radius: f64,
    /// Original travel time `T_orig` [s].
    pub duration: f64,
    /// Angle of the path's start point on the circle [rad].
    pub start_angle: f64,
    /// Number of revolutions (positive: counter-clockwise).
    pub revolutions: f64,
    /// Radial distance of the robot's initial CoM outside the circle [m].
    pub start_offset: f64,
    /// Angle of the robot's initial CoM as seen from the centre [rad].
    pub start_offset_angle: f64,
}

impl Default for PaperTask {
    fn default() -> Self {
        Self::paper()
    }
}

impl PaperTask {
    /// The spec's task: centre `(0.18, 0.75)`, `R = 0.08`, `T_orig = 2 s`, one CCW revolution from
    /// `−π/2`; robot at rest with its CoM `0.03 m` outside the circle at `−π/4`.
    pub fn paper() -> Self {
        Self {
            centre: [0.18, 0.75],
            radius: 0.08,
            duration: 2.0,
            start_angle: -FRAC_PI_2,
            revolutions: 1.0,
            start_offset: 0.03,
            start_offset_angle: -FRAC_PI_4,
        }
    }

    /// The CoM reference at original time `s` [s] (clamped to `[0, T_orig]`).
    pub fn com_reference(&self, s: f64) -> ComState {
        let tau = (s / self.duration).clamp(0.0, 1.0);
        let sweep = TAU * self.revolutions;
        let (sig, dsig, ddsig) = min_jerk(tau);
        let angle = self.start_angle + sweep * sig;
        let w = sweep * dsig / self.duration;
        let dw = sweep * ddsig / (self.duration * self.duration);
        let (sn, cs) = angle.sin_cos();
        let r = self.radius;
        ComState {
            p: [self.centre[0] + r * cs, self.centre[1] + r * sn],
            dp: [-r * w * sn, r * w * cs],
            ddp: [-r * (dw * sn + w * w * cs), r * (dw * cs - w * w * sn)],
        }
    }

    /// The joint reference at original time `s` [s], by [`PositioningTool::com_ik`].
    pub fn joint_reference(&self, s: f64) -> Result<JointState> {
        let c = self.com_reference(s);
        PositioningTool::com_ik(c.p, c.dp, c.ddp)
    }

    /// The robot's initial CoM [m].
    pub fn start_com(&self) -> [f64; 2] {
        let r = self.radius + self.start_offset;
        let (sn, cs) = self.start_offset_angle.sin_cos();
        [self.centre[0] + r * cs, self.centre[1] + r * sn]
    }

    /// The robot's initial joint positions `[q1 (m), q2 (rad)]` (it starts at rest).
    pub fn start_joint_positions(&self) -> Result<[f64; 2]> {
        Ok(PositioningTool::com_ik(self.start_com(), [0.0; 2], [0.0; 2])?.q)
    }

    /// The joint path at `n` (in `2..=MAX_PATH_SAMPLES`) uniform original times over `[0, T_orig]`.
    pub fn sample_joint_path(&self, n: usize) -> Result<JointSamples> {
        check_positive("duration", self.duration)?;
        check_positive("radius", self.radius)?;
        if n < 2 {
            return Err(Error::TooFewPoints { field: "n", min: 2, got: n });
        }
        if n > MAX_PATH_SAMPLES {
            return Err(Error::invalid("n", format!("must be at most {MAX_PATH_SAMPLES}, got {n}")));
        }
        let mut out = JointSamples {
            s: Vec::with_capacity(n),
            q: Vec::with_capacity(2 * n),
            dq: Vec::with_capacity(2 * n),
            ddq: Vec::with_capacity(2 * n),
        };
        for i in 0..n {
            let s = self.duration * i as f64 / (n - 1) as f64;
            let j = self.joint_reference(s)?;
            out.s.push(s);
            out.q.extend_from_slice(&j.q);
            out.dq.extend_from_slice(&j.dq);
            out.ddq.extend_from_slice(&j.ddq);
        }
        Ok(out)
    }

    /// The joint path as a [`PiecewisePath`] through `n ≥ 2` samples (quintic Hermite between
    /// them; `n = 201` is accurate to about 1e-9 rad).
    pub fn joint_path(&self, n: usize) -> Result<PiecewisePath> {
        let j = self.sample_joint_path(n)?;
        PiecewisePath::sampled(&j.s, &j.q, &j.dq, &j.ddq, 2)
    }
}

/// Most samples of the paper's joint path (far finer than its quintic pieces need): a size a
/// user mistypes must be an error, not an allocation that aborts the process.
pub const MAX_PATH_SAMPLES: usize = 10_000_000;

/// Minimum-jerk profile `σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵` and its first two derivatives.
fn min_jerk(t: f64) -> (f64, f64, f64) {
    let t2 = t * t;
    (t2 * t * (10.0 - 15.0 * t + 6.0 * t2), 30.0 * t2 * (1.0 - 2.0 * t + t2), 60.0 * t * (1.0 - 3.0 * t + 2.0 * t2))
}
