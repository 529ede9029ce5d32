//! The likely cause of a run whose plant diverged, named by its scenario key (cold: once per
//! failed run): the controller's pole too fast for `sim.dt`, a payload that dominates a joint's
//! inertia, else the core's own diagnosis (stiff friction: `sim.substeps`; `sim.dt`).

use trajscale::sim::DIVERGED_CAUSE;
use trajscale::{Dynamics, PidConfig};

use crate::build::Robot;
use crate::error::{core, KeyError};
use crate::schema::Settings;

/// How many times a payload must multiply a joint's inertia (at the start pose) to be named the
/// cause: beyond, the mass matrix is ill-conditioned (the light joints' coupling to the heavy
/// ones stiff), as a payload of 1e6 kg on the Panda (ratios above 1e5) diverges at 1 kHz.
pub(crate) const PAYLOAD_DOMINATES: f64 = 100.0;

/// The error of a failed run: a divergence reported by the core with the cause this scenario
/// makes likely and its key; any other error as it is.
pub(crate) fn diagnose(settings: &Settings, robot: &Robot, q0: &[f64], err: trajscale::Error) -> KeyError {
    let trajscale::Error::InvalidConfig { field, reason } = &err else { return core("", err) };
    let Some((at, cause)) = reason.split_once(DIVERGED_CAUSE) else { return core("", err) };
    let likely = |key: &str, cause: String| KeyError::new(key, format!("{at}{DIVERGED_CAUSE}{cause}"));
    if *field != "sim.dt" {
        // Stiff friction for RK4's steps: the core's cause and key.
        return likely(field, cause.to_string());
    }
    let (dt, omega, kind) = (settings.sim.dt, settings.controller.omega, settings.controller.kind.as_str());
    let limit = gains(kind).map_or(f64::INFINITY, pole_limit);
    if omega * dt > limit {
        return likely(
            "controller.omega",
            format!(
                "the controller's pole ω = {omega} rad/s is too fast for sim.dt = {dt} s (its sampled loop is unstable above ω·dt = {limit:.3} for {kind}, here {:.3}); lower controller.omega or sim.dt",
                omega * dt
            ),
        );
    }
    let change = settings.plant.payload_change.as_ref().map(|c| ("plant.payload_change.mass", c.mass));
    for (key, mass) in [("plant.payload.mass", settings.plant.payload.mass)].into_iter().chain(change) {
        if let Some((joint, ratio)) = payload_dominance(settings, robot, mass, q0) {
            if ratio > PAYLOAD_DOMINATES {
                return likely(
                    key,
                    format!(
                        "a payload of {mass:.3e} kg makes joint {}'s inertia {ratio:.1e} times the arm's own (an ill-conditioned mass matrix); lower {key} or sim.dt",
                        joint + 1
                    ),
                );
            }
        }
    }
    likely("sim.dt", cause.to_string())
}

/// The error dynamics' gains on acceleration per `[controller] kind`, as multiples of
/// `(ω², ω, ω³)`: `(K_p, K_d, K_i)`, the laws' own at `ω = 1` (the triple pole of
/// `PidConfig::triple_pole`, PD + gravity's double pole).
fn gains(kind: &str) -> Option<(f64, f64, f64)> {
    if kind == "pd_gravity" {
        let (kp, kd) = crate::pd_double_pole(1.0);
        return Some((kp, kd, 0.0));
    }
    let pid = PidConfig::triple_pole(1.0, &[1.0]).ok()?;
    Some((pid.kp[0], pid.kd[0], pid.ki[0]))
}

/// The largest `ω·dt` [1] at which the sampled loop `ë = −(K_p·e + K_d·ė + K_i·∫e)` (the
/// torque held over each period, the integral summed per sample) is stable, by bisection on the
/// spectral radius of its one-period map. Computed torque: `2/3` (`K_d·dt = 2`).
pub(crate) fn pole_limit((kp, kd, ki): (f64, f64, f64)) -> f64 {
    let (mut stable, mut unstable) = (0.0, 10.0);
    for _ in 0..50 {
        let x = 0.5 * (stable + unstable);
        if spectral_radius(&one_period(x * x * kp, x * kd, x * x * x * ki)) > 1.0 + 1e-9 {
            unstable = x;
        } else {
            stable = x;
        }
    }
    stable
}

/// The map of `(e, ė, Σe·dt before)` over one period `dt = 1` of the loop with gains `(K_p·dt²,
/// K_d·dt, K_i·dt³)`: exact for the double integrator under the held acceleration `u`. Without
/// an integral gain the sum is left out (its eigenvalue 1 decouples).
fn one_period(kp: f64, kd: f64, ki: f64) -> Vec<Vec<f64>> {
    // u = −(kp·e + kd·ė + ki·(z + e)), the sum z updated with this sample's error first.
    let (ue, uv, uz) = (-(kp + ki), -kd, -ki);
    let mut map = vec![vec![1.0 + 0.5 * ue, 1.0 + 0.5 * uv, 0.5 * uz], vec![ue, 1.0 + uv, uz], vec![1.0, 0.0, 1.0]];
    if ki == 0.0 {
        map.truncate(2);
        map.iter_mut().for_each(|row| row.truncate(2));
    }
    map
}

/// `ρ(A)` as `‖A^(2^30)‖^(2^-30)`, by squaring with the scale kept in a logarithm.
fn spectral_radius(a: &[Vec<f64>]) -> f64 {
    let n = a.len();
    let mut b = a.to_vec();
    let mut log = 0.0;
    let mut weight = 1.0;
    for _ in 0..30 {
        let norm = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(norm > 0.0) {
            return 0.0;
        }
        log += weight * norm.ln();
        b.iter_mut().flatten().for_each(|v| *v /= norm);
        b = (0..n).map(|i| (0..n).map(|j| (0..n).map(|k| b[i][k] * b[k][j]).sum()).collect()).collect();
        weight *= 0.5;
    }
    let norm = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    (log + weight * norm.ln()).exp()
}

/// The joint whose inertia (the diagonal of `M` at `q0`) a payload of `mass` [kg] multiplies
/// most, and by how much; `None` if the plant cannot be built.
fn payload_dominance(settings: &Settings, robot: &Robot, mass: f64, q0: &[f64]) -> Option<(usize, f64)> {
    let n = q0.len();
    let (with, without) = (robot.plant(&settings.plant, mass).ok()?, robot.plant(&settings.plant, 0.0).ok()?);
    let (mut m_with, mut m_without) = (vec![0.0; n * n], vec![0.0; n * n]);
    with.mass_matrix(q0, &mut m_with);
    without.mass_matrix(q0, &mut m_without);
    (0..n)
        .map(|j| (j, m_with[j * n + j] / m_without[j * n + j]))
        .filter(|(_, r)| r.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_computed_torque_loop_is_stable_up_to_a_derivative_gain_of_2_over_dt() {
        // K_d·dt = 3·ω·dt = 2: the sampled PD on a double integrator's known bound (a real pole
        // of the map at −1), here with the integral too (it moves the bound by < 1e-3).
        assert!((pole_limit(gains("computed_torque").unwrap()) - 2.0 / 3.0).abs() < 1e-3);
        // PD + gravity (K_p = ω², K_d = 2ω, no integral): at its bound the largest root of the
        // one-period map's characteristic polynomial, written out here, has modulus 1.
        let x = pole_limit(gains("pd_gravity").unwrap());
        let (kp, kd) = (x * x, 2.0 * x);
        // Characteristic polynomial of [[1 − kp/2, 1 − kd/2], [−kp, 1 − kd]]: z² − tr·z + det.
        let (tr, det) = (2.0 - kp / 2.0 - kd, (1.0 - kp / 2.0) * (1.0 - kd) + kp * (1.0 - kd / 2.0));
        let disc = tr * tr - 4.0 * det;
        let largest = if disc >= 0.0 { (tr.abs() + disc.sqrt()) / 2.0 } else { det.sqrt() };
        assert!((largest - 1.0).abs() < 1e-6, "ω·dt = {x}: |z| = {largest}");
    }
}
