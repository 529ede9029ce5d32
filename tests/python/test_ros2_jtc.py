"""The joint_trajectory_controller fed with a speed-scaling factor: its own arithmetic replayed
(``traj_time += period · factor``, the command sampled at ``traj_time + period``, velocities not
scaled), with three factors made from the same tracking error: one that steps (the policy's factor
applied at once), one that ramps at a bounded slope (``rate_slew``), and trajscale's speed factor of
the governed rate (``rate_accel``, ``rate_jerk``: bounded slope and bounded curvature). The
commanded position's acceleration jumps with the first and is bounded with the others; its jerk
jumps with the first two and is bounded with trajscale's factor.

Bound. Commands c_k = q(τ_k + h) with τ_k = τ_{k-1} + h·f_k. By Taylor's theorem with remainder,
    c_{k+1} − 2c_k + c_{k-1} = q'(σ)·h·(f_{k+1} − f_k) + ½ q''(ξ₁)(h f_{k+1})² + ½ q''(ξ₂)(h f_k)²,
σ = τ_k + h, so per joint the finite-difference acceleration a_k = (c_{k+1} − 2c_k + c_{k-1}) / h² obeys
    |a_k| ≤ V·|f_{k+1} − f_k| / h + ½ A (f_{k+1}² + f_k²),   V = max|q'|, A = max|q''|,
and |a_k| ≥ |q'(σ)|·|f_{k+1} − f_k| / h − ½ A (f_{k+1}² + f_k²). With |f_{k+1} − f_k| ≤ r·h (a factor
whose slope is bounded by r [1/s]) and f ≤ 1: |a_k| ≤ V·r + A. A step Δf in one cycle instead gives
at least |q'(σ)|·Δf / h − A: it grows with the controller's rate.

Jerk. The same expansion one order further, with u₋₁ = −h f_k, u₁ = h f_{k+1}, u₂ = h (f_{k+1} + f_{k+2})
and a remainder bounded by J = max|q‴|, gives for j_k = (c_{k+2} − 3c_{k+1} + 3c_k − c_{k-1}) / h³
    |j_k| ≤ V·|f_{k+2} − 2f_{k+1} + f_k| / h² + ½ A |(f_{k+1} + f_{k+2})² − 3f_{k+1}² − f_k²| / h
            + J/6 ((f_{k+1} + f_{k+2})³ + 3f_{k+1}³ + f_k³),
and |j_k| ≥ |q'(σ)|·|f_{k+2} − 2f_{k+1} + f_k| / h² minus the other two terms. A factor whose slope
changes within one cycle (a ramp that starts or ends, as with ``rate_slew``) has a second difference
r·h there, so the jerk jumps by about |q'|·r / h. A factor with |d²f/dt²| ≤ j has second differences
of at most j·h², which with f ≤ 1 gives |j_k| ≤ V·j + A (3r + r²h/2) + 2J.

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
RATE_ACCEL, RATE_JERK = 2.0, 20.0  # trajscale's factor: |df/dt| <= 2 1/s, |d²f/dt²| <= 20 1/s²
E_OK = 4.0  # hyperbolic policy: factor e_ok / e, clamped to [0.2, 1]
ROUNDOFF = 1e-12  # [rad]: the commands' rounding, which the finite differences divide by h² or h³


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


def scaler(kind):
    """A time scaler in mode "absolute" (its rate is the policy's factor, here at most 1) whose rate
    steps at each check ("stepped"), ramps at RATE_ACCEL ("slewed"), or is governed ("trajscale")."""
    limits = {
        "stepped": {},
        "slewed": {"rate_slew": RATE_ACCEL},
        "trajscale": {"rate_accel": RATE_ACCEL, "rate_jerk": RATE_JERK},
    }[kind]
    return ts.TimeScaler(T, 0.05, ts.Hyperbolic(E_OK, 0.2, 1.0), mode="absolute", **limits)


def factor(kind, t, error):
    """The speed-scaling factor the controller reads in each cycle: trajscale's ``speed_factor()``
    (a fraction; with rate limits its change is bounded) after the scaler's update at ``t``."""
    s = scaler(kind)
    out = np.empty(len(t))
    for k, (tk, ek) in enumerate(zip(t, error)):
        s.update(tk, ek)
        out[k] = s.speed_factor()
    return out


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


def acceleration_terms(f):
    """Per cycle k = 1 .. n-2: the factor's change f_{k+1} − f_k [1] and the acceleration bound's
    other term ½ A (f_{k+1}² + f_k²) per joint [rad/s²] (the module docstring)."""
    fk, fk1 = f[1:-1], f[2:]
    return (fk1 - fk)[:, None], 0.5 * A * (fk1**2 + fk**2)[:, None]


def jerk_terms(f):
    """Per cycle k = 1 .. n-3: the factor's second difference f_{k+2} − 2f_{k+1} + f_k [1], and the
    jerk bound's two other terms per joint [rad/s³] (the module docstring)."""
    fk, fk1, fk2 = f[1:-2], f[2:-1], f[3:]
    second = (fk2 - 2 * fk1 + fk)[:, None]
    quadratic = 0.5 * A * np.abs((fk1 + fk2) ** 2 - 3 * fk1**2 - fk**2)[:, None] / PERIOD
    remainder = J / 6 * ((fk1 + fk2) ** 3 + 3 * fk1**3 + fk**3)[:, None]
    return second, quadratic + remainder


def replay(f):
    return ros.jtc_replay(minimum_jerk_trajectory(), f, PERIOD)


@pytest.fixture(scope="module")
def runs():
    """Per kind of factor: the factor per cycle and the replayed controller's output, over 6 s."""
    t = clock(6.0)
    error = tracking_error(t)
    out = {}
    for kind in ("stepped", "slewed", "trajscale"):
        f = factor(kind, t, error)
        out[kind] = (f, replay(f))
    return out


def test_the_replayed_controller_follows_the_trajectory_at_the_factor():
    # Factor 1: the command is the trajectory one period ahead (independent closed form).
    out = replay(np.ones(len(clock(T + 0.5))))
    tau = np.clip((out["t"] + PERIOD) / T, 0.0, 1.0)
    np.testing.assert_allclose(out["q"], np.outer(10 * tau**3 - 15 * tau**4 + 6 * tau**5, D), atol=1e-12)
    # Its acceleration is the path's: within A (plus the O(h) of the finite difference).
    assert np.all(np.abs(acceleration(out["q"])) <= A + 1e-3)


def test_the_factors(runs):
    # All three go to e_ok / 8 % = 0.5 and back to 1, reach the trajectory's end and are 0 once the
    # scaler has finished; the stepped one in one cycle, the others within their limits.
    middle = (clock(6.0) > 1.5) & (clock(6.0) < 2.0)
    for kind, (f, out) in runs.items():
        np.testing.assert_allclose(f[middle], 0.5, atol=1e-9)
        assert f.max() <= 1.0 + 1e-12 and f[-1] == 0.0
        np.testing.assert_allclose(out["q"][-1], D, atol=1e-12)
    steps = np.abs(np.diff(runs["stepped"][0]))
    np.testing.assert_allclose(steps[steps > 1e-9], [0.5, 0.5, 1.0])  # down, up, and 0 once finished
    for kind in ("slewed", "trajscale"):
        f = runs[kind][0]
        moving = f[: np.flatnonzero(f)[-1] + 1]  # the rate without limits drops to 0 when it finishes
        assert np.abs(np.diff(moving)).max() <= RATE_ACCEL * PERIOD * (1 + 1e-9)
    f = runs["trajscale"][0]  # ... the governed rate comes to rest
    assert np.abs(np.diff(f, 2)).max() <= RATE_JERK * PERIOD**2 * (1 + 1e-9)
    assert f[0] == 0.0  # trajscale's governed rate starts at rest (and comes to rest at the end)
    # The controller's traj_time and trajscale's s integrate the same factor, by steps and exactly:
    # they stay within one cycle's step, which the controller's look-ahead of one period covers.
    s_exact = scaler("trajscale").run(clock(6.0), tracking_error(clock(6.0)))["s"]
    assert np.abs(runs["trajscale"][1]["traj_time"] - s_exact).max() <= PERIOD
    s = scaler("trajscale")
    s.update(0.0, 1.0)
    s.update(1.0, 1.0)
    assert s.speed_factor(percent=True) == pytest.approx(100 * s.speed_factor())  # UR's unit


def test_a_stepped_factor_makes_the_acceleration_jump_and_bounded_ones_do_not(runs):
    bound = V * RATE_ACCEL + A * 1.0**2
    for kind in ("slewed", "trajscale"):
        f, out = runs[kind]
        a = np.abs(acceleration(out["q"]))
        change, rest = acceleration_terms(f)
        assert np.all(a <= V * np.abs(change) / PERIOD + rest + ROUNDOFF / PERIOD**2)  # per cycle
        assert np.all(a <= bound), (kind, a.max(axis=0), bound)  # and V·r + A·f_max² overall

    # The stepped factor: at the step the acceleration is at least |q'(σ)|·Δf/h − A.
    f, out = runs["stepped"]
    a = np.abs(acceleration(out["q"]))
    change, rest = acceleration_terms(f)
    lower = speed(out["traj_time"][1:-1] + PERIOD) * np.abs(change) / PERIOD - rest
    assert np.all(a >= lower)
    k = int(np.argmax(lower[:, 0]))
    assert np.abs(change[k, 0]) == pytest.approx(0.5)
    assert np.all(lower[k] > 10 * bound), (lower[k], bound)  # far beyond the bounded factors


def test_a_ramp_makes_the_jerk_jump_and_trajscales_factor_does_not(runs):
    # rate_slew bounds the factor's slope but its slope switches on and off within a cycle: there
    # the commanded jerk is at least |q'(σ)|·r·h / h² minus the other terms.
    f, out = runs["slewed"]
    j = np.abs(jerk(out["q"]))
    second, rest = jerk_terms(f)
    assert np.all(j <= V * np.abs(second) / PERIOD**2 + rest + ROUNDOFF / PERIOD**3)  # at every cycle
    lower = speed(out["traj_time"][1:-2] + PERIOD) * np.abs(second) / PERIOD**2 - rest
    assert np.all(j >= lower)
    k = int(np.argmax(lower[:, 0]))
    assert np.abs(second[k, 0]) == pytest.approx(RATE_ACCEL * PERIOD, rel=1e-6)

    # trajscale's factor: |d²f/dt²| <= RATE_JERK, so V·j + A (3r + r²h/2) + 2J bounds the jerk.
    f, out = runs["trajscale"]
    j = np.abs(jerk(out["q"]))
    second, rest = jerk_terms(f)
    assert np.all(j <= V * np.abs(second) / PERIOD**2 + rest + ROUNDOFF / PERIOD**3)
    bound = V * RATE_JERK + A * (3 * RATE_ACCEL + RATE_ACCEL**2 * PERIOD / 2) + 2 * J
    assert np.all(j <= bound), (j.max(axis=0), bound)
    assert np.all(lower[k] > 10 * bound), (lower[k], bound)  # the ramp's jerk is far beyond it


def test_the_commanded_velocity_is_the_trajectorys_not_the_motions():
    # The controller samples velocities of the trajectory's own time: at factor 0.5 the position
    # command moves at half the sampled velocity (what trajscale's scaled dq_ref corrects).
    out = replay(np.full(len(clock(2.0)), 0.5))
    k = len(out["t"]) // 2
    moving = (out["q"][k + 1] - out["q"][k - 1]) / (2 * PERIOD)
    np.testing.assert_allclose(moving, 0.5 * out["dq"][k], rtol=1e-3)
