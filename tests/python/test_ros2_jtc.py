"""The joint_trajectory_controller fed with a speed-scaling factor: its own arithmetic replayed
(``traj_time += period · factor``, the command sampled at ``traj_time + period``, velocities not
scaled), once with a factor that steps and once with trajscale's factor, whose change per second is
bounded. The commanded position's acceleration is bounded analytically in the second case and
jumps in the first.

Bound. Commands c_k = q(τ_k + h) with τ_k = τ_{k-1} + h·f_k. By Taylor's theorem with remainder,
    c_{k+1} − 2c_k + c_{k-1} = q'(σ)·h·(f_{k+1} − f_k) + ½ q''(ξ₁)(h f_{k+1})² + ½ q''(ξ₂)(h f_k)²,
σ = τ_k + h, so per joint the finite-difference acceleration a_k = (c_{k+1} − 2c_k + c_{k-1}) / h² obeys
    |a_k| ≤ V·|f_{k+1} − f_k| / h + ½ A (f_{k+1}² + f_k²),   V = max|q'|, A = max|q''|,
and |a_k| ≥ |q'(σ)|·|f_{k+1} − f_k| / h − ½ A (f_{k+1}² + f_k²). With |f_{k+1} − f_k| ≤ r·h (trajscale's
factor, slew r [1/s]) and f ≤ 1: |a_k| ≤ V·r + A. A step Δf in one cycle instead gives at least
|q'(σ)|·Δf / h − A: it grows with the controller's rate.

Jerk. The same expansion one order further, with u₋₁ = −h f_k, u₁ = h f_{k+1}, u₂ = h (f_{k+1} + f_{k+2})
and a remainder bounded by J = max|q‴|, gives for j_k = (c_{k+2} − 3c_{k+1} + 3c_k − c_{k-1}) / h³
    |j_k| ≤ V·|f_{k+2} − 2f_{k+1} + f_k| / h² + ½ A |(f_{k+1} + f_{k+2})² − 3f_{k+1}² − f_k²| / h
            + J/6 ((f_{k+1} + f_{k+2})³ + 3f_{k+1}³ + f_k³),
and |j_k| ≥ |q'(σ)|·|f_{k+2} − 2f_{k+1} + f_k| / h² minus the other two terms. A factor whose slope
changes within one cycle (a ramp that starts or ends, as with ``rate_slew``) has a second difference
r·h there, so the jerk jumps by about |q'|·r / h; a factor with bounded |d²f/dt²| keeps it bounded.

The trajectory is a rest-to-rest minimum-jerk quintic over T (as MoveIt's time parameterization
would hand it to the controller, with positions, velocities and accelerations at 7 points), for which
V = 15/8 · d/T, A = 10/√3 · d/T² and J = 60 · d/T³ exactly.
"""

import math

import numpy as np
import pytest

import trajscale as ts
from trajscale import ros

T, D = 3.0, np.array([1.2, -0.8])  # duration [s], displacement per joint [rad]
V = 15 / 8 * np.abs(D) / T  # max |q'| [rad/s]
A = 10 / math.sqrt(3) * np.abs(D) / T**2  # max |q''| [rad/s²]
J = 60 * np.abs(D) / T**3  # max |q‴| [rad/s³]
PERIOD = 0.002  # the controller manager's update rate: 500 Hz (a UR e-Series)
SLEW = 2.0  # trajscale's factor: |df/dt| <= 2 1/s
E_OK = 4.0  # hyperbolic policy: factor e_ok / e, clamped to [0.2, 1]


def minimum_jerk_trajectory(points=7):
    """The quintic 0 → D over T sampled at ``points`` instants with its exact velocity and acceleration."""
    t = np.linspace(0.0, T, points)
    tau = t / T
    blend = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    dblend = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T
    ddblend = (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2
    return ros.JointTrajectory(("j1", "j2"), t, np.outer(blend, D), np.outer(dblend, D), np.outer(ddblend, D))


def clock(seconds):
    return PERIOD * np.arange(round(seconds / PERIOD))


def tracking_error(t):
    """A tracking error [%] that rises when the robot meets a disturbance at 0.6 s and falls at 2.0 s."""
    return np.where((t >= 0.6) & (t < 2.0), 8.0, 1.0)


def trajscale_factor(t, error, slew):
    """trajscale's speed-scaling factor for the controller: the governed rate ds/dt of a time scaler
    in mode "absolute" (rate = the policy's factor, here at most 1), changing at most ``slew`` [1/s]
    (None: it steps at each check)."""
    scaler = ts.TimeScaler(T, 0.05, ts.Hyperbolic(E_OK, 0.2, 1.0), mode="absolute", rate_slew=slew)
    rate = scaler.run(t, error)["rate"]
    # Once the scaler's own clock has reached the end it reports rate 0; the controller, whose
    # trajectory time lags it slightly, still needs the last factor to finish.
    last = np.flatnonzero(rate > 0)[-1]
    rate[last + 1 :] = rate[last]
    return rate


def acceleration(q):
    """The commanded positions' finite-difference acceleration a_k (k = 1 .. n-2) [rad/s²]."""
    return (q[2:] - 2 * q[1:-1] + q[:-2]) / PERIOD**2


def jerk(q):
    """The commanded positions' finite-difference jerk j_k (k = 1 .. n-3) [rad/s³]."""
    return (q[3:] - 3 * q[2:-1] + 3 * q[1:-2] - q[:-3]) / PERIOD**3


def speed(sigma):
    """|q'(σ)| of the minimum-jerk quintic at trajectory times σ [s] (rows) per joint (columns)."""
    tau = np.clip(np.asarray(sigma) / T, 0.0, 1.0)[..., None]
    return np.abs(D) / T * 30 * tau**2 * (1 - tau) ** 2


def jerk_terms(f):
    """Per cycle k = 1 .. n-3: the factor's second difference f_{k+2} − 2f_{k+1} + f_k [1], and the
    jerk bound's two other terms (the module docstring) per joint [rad/s³]."""
    fk, fk1, fk2 = f[1:-2], f[2:-1], f[3:]
    second = (fk2 - 2 * fk1 + fk)[:, None]
    quadratic = 0.5 * A * np.abs((fk1 + fk2) ** 2 - 3 * fk1**2 - fk**2)[:, None] / PERIOD
    remainder = J / 6 * ((fk1 + fk2) ** 3 + 3 * fk1**3 + fk**3)[:, None]
    return second, quadratic + remainder


def replay(factor):
    return ros.jtc_replay(minimum_jerk_trajectory(), factor, PERIOD)


def test_the_replayed_controller_follows_the_trajectory_at_the_factor():
    # Factor 1: the command is the trajectory one period ahead (independent closed form).
    out = replay(np.ones(len(clock(T + 0.5))))
    tau = np.clip((out["t"] + PERIOD) / T, 0.0, 1.0)
    np.testing.assert_allclose(out["q"], np.outer(10 * tau**3 - 15 * tau**4 + 6 * tau**5, D), atol=1e-12)
    # Its acceleration is the path's: within A (plus the O(h) of the finite difference).
    assert np.all(np.abs(acceleration(out["q"])) <= A + 1e-3)


def test_a_stepped_factor_makes_the_acceleration_jump_and_trajscales_stays_bounded():
    t = clock(6.0)
    error = tracking_error(t)
    stepped = trajscale_factor(t, error, slew=None)
    bounded = trajscale_factor(t, error, slew=SLEW)

    # The factors: both go 1 → 0.5 → 1 (e_ok / 8 % = 0.5); one in a cycle, the other at SLEW.
    assert stepped.min() == pytest.approx(0.5) and bounded.min() == pytest.approx(0.5)
    step = np.abs(np.diff(stepped))
    assert step.max() == pytest.approx(0.5)
    assert np.abs(np.diff(bounded)).max() <= SLEW * PERIOD * (1 + 1e-9)

    runs = {name: replay(f) for name, f in [("stepped", stepped), ("bounded", bounded)]}
    for out in runs.values():  # both reach the end of the trajectory within the 6 s
        np.testing.assert_allclose(out["q"][-1], D, atol=1e-12)

    # trajscale's factor: the analytic bound V·r + A·f_max² holds at every cycle.
    a_bounded = np.abs(acceleration(runs["bounded"]["q"]))
    bound = V * SLEW + A * 1.0**2
    assert np.all(a_bounded <= bound), (a_bounded.max(axis=0), bound)

    # The stepped factor: at the step the acceleration is at least |q'(σ)|·Δf/h − A.
    a_stepped = np.abs(acceleration(runs["stepped"]["q"]))
    k = int(np.argmax(step[1:])) + 1  # f_{k+1} − f_k is the step (a_k uses f_k and f_{k+1})
    sigma = runs["stepped"]["traj_time"][k] + PERIOD
    tau = sigma / T
    speed = np.abs(D) / T * 30 * tau**2 * (1 - tau) ** 2  # |q'(σ)| of the minimum-jerk quintic
    lower = speed * step[k] / PERIOD - A
    assert np.all(a_stepped[k - 1] >= lower)  # a_stepped[i] is a_{i+1}
    assert np.all(lower > 10 * bound), (lower, bound)  # ... which is far beyond trajscale's bound
    # And the jump grows with the update rate: at 1 kHz the same step gives twice the lower bound.
    assert np.all(speed * step[k] / (PERIOD / 2) - A > 2 * lower)


def test_the_commanded_velocity_is_the_trajectorys_not_the_motions():
    # The controller samples velocities of the trajectory's own time: at factor 0.5 the position
    # command moves at half the sampled velocity (what trajscale's scaled dq_ref corrects).
    out = replay(np.full(len(clock(2.0)), 0.5))
    k = len(out["t"]) // 2
    moving = (out["q"][k + 1] - out["q"][k - 1]) / (2 * PERIOD)
    np.testing.assert_allclose(moving, 0.5 * out["dq"][k], rtol=1e-3)


def test_a_factor_ramp_makes_the_jerk_jump():
    # trajscale's rate_slew factor keeps the acceleration bounded, but its slope switches on and off
    # within a cycle: there the commanded jerk is at least |q'(σ)|·r·h / h² minus the other terms.
    t = clock(6.0)
    factor = trajscale_factor(t, tracking_error(t), slew=SLEW)
    out = replay(factor)
    j = np.abs(jerk(out["q"]))
    second, rest = jerk_terms(factor)
    sigma = out["traj_time"][1:-2] + PERIOD
    assert np.all(j <= V * np.abs(second) / PERIOD**2 + rest)  # the bound holds at every cycle
    lower = speed(sigma) * np.abs(second) / PERIOD**2 - rest
    assert np.all(j >= lower)
    k = int(np.argmax(lower[:, 0]))  # the largest lower bound: where the first ramp starts
    assert np.abs(second[k, 0]) == pytest.approx(SLEW * PERIOD, rel=1e-6)
    assert lower[k, 0] > 100.0  # [rad/s³]: ~ |q'|·r/h = 0.31 rad/s · 2 /s / 2 ms for joint 1
