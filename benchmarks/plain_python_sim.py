"""The paper's closed loop written the way a Python user would: numpy model, scipy integrator.

An independent baseline for the Rust engine (``trajscale.simulate`` on ``paper_sim2``): the 2-DOF
positioning tool of ``docs/positioning-tool.md`` written from the spec (no code shared with
``crates/trajscale/src/robot``), the computed-torque PID controller with the Rust controller's
anti-windup, a 1 kHz zero-order hold with ``scipy.integrate.solve_ivp`` (RK45, adaptive) between
samples, the circle reference from exact inverse kinematics (no sampled path), and the time
scaling done by ``trajscale.TimeScaler`` fed with the CoM error in % of R at each tick.

What differs from the Rust engine, on purpose (two ways to the same number):

- mass matrix from body Jacobians ``M = Σ m·Jᵀ·J + J·ω·ωᵀ``; its derivative ``∂M/∂q2`` for the
  Coriolis terms by complex-step differentiation (exact to rounding), ``C·q̇`` from the general
  Lagrangian form ``Ṁ·q̇ − ½·∂(q̇ᵀ·M·q̇)/∂q``; Rust uses hand-derived closed forms;
- adaptive RK45 at ``rtol = 1e-10, atol = 1e-12`` per control period; Rust uses one classical RK4
  step per period;
- reference ``θ(s)`` from the circle's exact IK; Rust interpolates 401 samples (quintic Hermite).

Units SI: m, rad, s, N, N·m; errors in % of the circle radius.

Run as a script to simulate paper_sim2's scaled run and print its summary::

    .venv/bin/python benchmarks/plain_python_sim.py [--duration SECONDS] [--nominal] [--on-path]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

import trajscale

# --- the robot (docs/positioning-tool.md) --------------------------------------------------------
G = 9.81
H, D1, L2, RB, A_DEPTH = 0.40, 0.20, 0.30, 0.15, 0.25
M1, M2, M3, M4 = 8.0, 4.0, 0.30, 0.10
J2, J3, J4 = 0.12, 0.0008, 0.0002
L3, L4 = 0.08, 0.06
F0, K_GS, L0, C_GS = 80.0, 150.0, 0.30, 4.0
L_P = 0.55
TORQUE_LIMITS = np.array([250.0, 12.0])

# --- the task -------------------------------------------------------------------------------------
CENTRE = np.array([0.18, 0.75])
RADIUS = 0.08
T_ORIG = 2.0
START_ANGLE = -math.pi / 2
START_OFFSET, START_OFFSET_ANGLE = 0.03, -math.pi / 4

# --- controller and loop --------------------------------------------------------------------------
OMEGA = 10.0
KD, KP, KI = 3 * OMEGA, 3 * OMEGA**2, OMEGA**3
INTEGRAL_LIMIT = 0.02
DT = 1e-3
EXTRA_TIME = 1.0

# --- paper_sim2's scaled run ----------------------------------------------------------------------
SCALER = dict(t_check=0.05, e1=0.5, e2=10.0, speedup=1.05, slowdown=0.77, mode="total", initial_check=True)

_H_CS = 1e-30  # complex-step size (no subtractive cancellation, any tiny step is exact)


class PositioningTool:
    """The positioning tool's dynamics ``τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q) + f_gs + f_fric``.

    ``friction = (b1 [N·s/m], b2 [N·m·s/rad])`` and ``payload`` [kg] are the plant's unknowns
    (zero in the controller's model). ``q = [q1 (m), q2 (rad)]``.
    """

    def __init__(self, friction=(0.0, 0.0), payload: float = 0.0, spring_damping: float = C_GS):
        self.friction = np.asarray(friction, dtype=float)
        self.payload = float(payload)
        self.c_gs = float(spring_damping)

    # Everything below depends on q2 only and accepts a complex q2 (for the complex step).
    @staticmethod
    def spring(q2):
        """Gas spring ``D = B − A``, length ``L``, axis ``u``, ``∂L/∂q2``, ``∂u/∂q2``, ``∂φ/∂q2``."""
        c, s = np.cos(q2), np.sin(q2)
        d = np.array([RB * c, RB * s + A_DEPTH])
        dd = np.array([-RB * s, RB * c])
        length = np.sqrt(d @ d)
        u = d / length
        dlen = u @ dd
        du = (dd - u * dlen) / length
        dphi = (d[0] * dd[1] - d[1] * dd[0]) / length**2
        return length, u, dlen, du, dphi

    def bodies(self, q2):
        """Per body: mass, rotational inertia, CoM Jacobian ``∂p/∂q`` (2×2), ``∂φ/∂q`` (2,)."""
        c, s = np.cos(q2), np.sin(q2)
        _, _, _, du, dphi = self.spring(q2)
        jac = lambda vx, vy: np.array([[0.0, vx], [1.0, vy]])  # noqa: E731  (∂/∂q1 is always (0, 1))
        return [
            (M1, 0.0, jac(0.0, 0.0), np.array([0.0, 0.0])),
            (M2, J2, jac(-L2 * s, L2 * c), np.array([0.0, 1.0])),
            (self.payload, 0.0, jac(-L_P * s, L_P * c), np.array([0.0, 1.0])),
            # cylinder: A + l3·u, A fixed on the column
            (M3, J3, jac(L3 * du[0], L3 * du[1]), np.array([0.0, dphi])),
            # rod: B − l4·u, B = P + rb·(cos q2, sin q2)
            (M4, J4, jac(-RB * s - L4 * du[0], RB * c - L4 * du[1]), np.array([0.0, dphi])),
        ]

    def mass_matrix(self, q):
        """``M(q)`` (2×2) [kg, kg·m, kg·m²]."""
        m = np.zeros((2, 2), dtype=np.result_type(q[1], float))
        for mass, inertia, jac, w in self.bodies(q[1]):
            m = m + mass * (jac.T @ jac) + inertia * np.outer(w, w)
        return m

    def mass_matrix_dq2(self, q2):
        """``∂M/∂q2`` by complex step (``M`` does not depend on ``q1``)."""
        return self.mass_matrix(np.array([0.0, q2 + 1j * _H_CS])).imag / _H_CS

    def coriolis(self, q, dq):
        """``C(q, q̇)·q̇ = Ṁ·q̇ − ½·∂(q̇ᵀ·M·q̇)/∂q`` [N, N·m]."""
        dm2 = self.mass_matrix_dq2(q[1])
        mdot = dm2 * dq[1]
        return mdot @ dq - 0.5 * np.array([0.0, dq @ dm2 @ dq])

    def gravity(self, q):
        """``∂V/∂q`` of gravity on every body [N, N·m]."""
        g = np.zeros(2)
        for mass, _, jac, _ in self.bodies(q[1]):
            g += mass * G * jac[1]
        return g

    def gas_spring(self, q, dq):
        """``f_gs = −(∂L/∂q)ᵀ·F``, ``F = F0 + k·(L0 − L) − c_gs·L̇`` [N, N·m]."""
        length, _, dlen, _, _ = self.spring(q[1])
        force = F0 + K_GS * (L0 - length) - self.c_gs * dlen * dq[1]
        return -np.array([0.0, dlen]) * force

    def bias(self, q, dq):
        """Everything but ``M·q̈``: ``C·q̇ + g + f_gs + f_fric`` [N, N·m]."""
        return self.coriolis(q, dq) + self.gravity(q) + self.gas_spring(q, dq) + self.friction * dq

    def forward(self, q, dq, tau):
        """``q̈ = M⁻¹·(τ − h)`` [m/s², rad/s²]."""
        return np.linalg.solve(self.mass_matrix(q), tau - self.bias(q, dq))


def com(q):
    """Arm CoM ``[x, y]`` [m]."""
    return np.array([L2 * math.cos(q[1]), H + q[0] + L2 * math.sin(q[1])])


def com_ik(p, dp=(0.0, 0.0), ddp=(0.0, 0.0)):
    """``q2 = arccos(x/l2)``, ``q1 = y − h − l2·sin q2`` and exact first/second derivatives."""
    q2 = math.acos(p[0] / L2)
    s, c = math.sin(q2), math.cos(q2)
    dq2 = -dp[0] / (L2 * s)
    ddq2 = -(ddp[0] + L2 * c * dq2**2) / (L2 * s)
    q = np.array([p[1] - H - L2 * s, q2])
    dq = np.array([dp[1] - L2 * c * dq2, dq2])
    ddq = np.array([ddp[1] - L2 * (c * ddq2 - s * dq2**2), ddq2])
    return q, dq, ddq


def circle(s):
    """CoM reference at original time ``s``: position, ``d/ds``, ``d²/ds²`` (quintic angle)."""
    tau = min(max(s / T_ORIG, 0.0), 1.0)
    sig = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    dsig = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T_ORIG
    ddsig = (60 * tau - 180 * tau**2 + 120 * tau**3) / T_ORIG**2
    ang, w, dw = START_ANGLE + 2 * math.pi * sig, 2 * math.pi * dsig, 2 * math.pi * ddsig
    cs, sn = math.cos(ang), math.sin(ang)
    p = CENTRE + RADIUS * np.array([cs, sn])
    dp = RADIUS * w * np.array([-sn, cs])
    ddp = RADIUS * (dw * np.array([-sn, cs]) - w * w * np.array([cs, sn]))
    return p, dp, ddp


def joint_path(s):
    """``θ(s), θ'(s), θ''(s)`` of the joint path, by exact IK of the circle."""
    return com_ik(*circle(s))


def start_state(on_path: bool):
    """Initial joints (at rest): the path's first point, or the spec's offset start."""
    if on_path:
        return joint_path(0.0)[0]
    r = RADIUS + START_OFFSET
    p = CENTRE + r * np.array([math.cos(START_OFFSET_ANGLE), math.sin(START_OFFSET_ANGLE)])
    return com_ik(p)[0]


class Controller:
    """Computed torque + PID, integral clamped at ±0.02 and not grown in saturated samples."""

    def __init__(self, model: PositioningTool):
        self.model = model
        self.integral = np.zeros(2)

    def step(self, q, dq, q_ref, dq_ref, ddq_ref):
        m, h = self.model.mass_matrix(q), self.model.bias(q, dq)
        e, de = q_ref - q, dq_ref - dq
        before = self.integral
        self.integral = np.clip(before + e * DT, -INTEGRAL_LIMIT, INTEGRAL_LIMIT)
        tau = m @ (ddq_ref + KD * de + KP * e + KI * self.integral) + h
        if np.any(np.abs(tau) > TORQUE_LIMITS):
            grew = np.abs(self.integral) > np.abs(before)
            if grew.any():
                self.integral = np.where(grew, before, self.integral)
                tau = m @ (ddq_ref + KD * de + KP * e + KI * self.integral) + h
        saturated = bool(np.any(np.abs(tau) > TORQUE_LIMITS))
        return np.clip(tau, -TORQUE_LIMITS, TORQUE_LIMITS), saturated


def simulate(
    duration: float | None = None,
    scaled: bool = True,
    start_on_path: bool = False,
    friction: float = 1.5,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> dict[str, np.ndarray]:
    """Runs the closed loop of paper_sim2 (``scaled``: its scaled run, else its ``none`` run)
    until ``s`` reaches ``T_orig`` plus 1 s, or until clock time ``duration`` [s] if given.

    Returns one row per control tick (recorded before the plant moves on, as the Rust trace):
    ``t, s, rate, error`` (CoM error [%] at this tick's reference), ``q, q_ref, tau, p, p_ref``
    (``(ticks, 2)``), ``saturated``; plus ``rhs_calls`` (plant evaluations, a scalar array).
    """
    plant = PositioningTool(friction=(0.0, friction))
    controller = Controller(PositioningTool())
    policy = trajscale.SemiConstant(SCALER["e1"], SCALER["e2"], SCALER["speedup"], SCALER["slowdown"])
    scaler = trajscale.TimeScaler(
        T_ORIG, SCALER["t_check"], policy, mode=SCALER["mode"], initial_check=SCALER["initial_check"]
    )
    q, dq = start_state(start_on_path), np.zeros(2)
    rows = {k: [] for k in ("t", "s", "rate", "error", "q", "q_ref", "tau", "p", "p_ref", "saturated")}
    rhs_calls = 0

    def rhs(_t, y, tau):
        return np.concatenate([y[2:], plant.forward(y[:2], y[2:], tau)])

    end = math.inf
    s_last = 0.0
    k = 0
    while True:
        t = k * DT
        if t > end + 1e-9 or (duration is not None and t > duration + 1e-9):
            break
        p = com(q)
        if scaled:
            # The error against the reference the scaler will check at: s_c = a·t + b.
            s_c = T_ORIG if scaler.finished else min(max(scaler.rate * t + scaler.offset, s_last), T_ORIG)
            error = 100.0 * np.linalg.norm(p - circle(s_c)[0]) / RADIUS
            s = scaler.update(t, error)
            rate, finished = scaler.rate, scaler.finished
        else:
            s = min(t, T_ORIG)
            finished = s >= T_ORIG
            rate = 0.0 if finished else 1.0
        s_last = s
        theta, dtheta, ddtheta = joint_path(s)
        q_ref, dq_ref, ddq_ref = theta, dtheta * rate, ddtheta * rate**2
        if finished and end == math.inf:
            end = t + EXTRA_TIME
        tau, saturated = controller.step(q, dq, q_ref, dq_ref, ddq_ref)
        p_ref = com(q_ref)
        for key, value in zip(
            rows, (t, s, rate, 100.0 * np.linalg.norm(p - p_ref) / RADIUS, q, q_ref, tau, p, p_ref, saturated)
        ):
            rows[key].append(value)
        sol = solve_ivp(rhs, (t, t + DT), np.concatenate([q, dq]), method="RK45", rtol=rtol, atol=atol, args=(tau,))
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")
        rhs_calls += sol.nfev
        q, dq = sol.y[:2, -1].copy(), sol.y[2:, -1].copy()
        k += 1
    out = {key: np.array(v) for key, v in rows.items()}
    out["rhs_calls"] = np.array(rhs_calls)
    return out


def summary(trace: dict[str, np.ndarray]) -> dict[str, float]:
    """The Rust summary's figures: travel time (first tick with zero rate), max error, RMS and
    max error up to the travel time, CoM path length, max |τ|, time at a torque limit."""
    t, e = trace["t"], trace["error"]
    done = np.nonzero(trace["rate"] == 0.0)[0]
    travel = float(t[done[0]]) if len(done) else math.nan
    moving = t <= travel
    return {
        "ticks": len(t),
        "simulated_time": float(t[-1]),
        "travel_time": travel,
        "max_error": float(e.max()),
        "max_error_2nd_half": float(e[(t >= travel / 2) & moving].max()) if len(done) else math.nan,
        "rms_error": float(np.sqrt(np.mean(e[moving] ** 2))),
        "path_length": float(np.linalg.norm(np.diff(trace["p"], axis=0), axis=1).sum()),
        "max_torque": np.abs(trace["tau"]).max(axis=0).tolist(),
        "saturation_time": float(trace["saturated"].sum() * DT),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=None, help="stop at this clock time [s]")
    ap.add_argument("--nominal", action="store_true", help="no time scaling (paper_sim2's `none` run)")
    ap.add_argument("--on-path", action="store_true", help="start at the path's first point")
    args = ap.parse_args()
    t0 = time.perf_counter()
    trace = simulate(args.duration, scaled=not args.nominal, start_on_path=args.on_path)
    wall = time.perf_counter() - t0
    info = summary(trace)
    info["wall_s"] = wall
    info["x_real_time"] = (len(trace["t"]) * DT) / wall
    info["rhs_calls"] = int(trace["rhs_calls"])
    for key, value in info.items():
        print(f"{key:>16}: {value}")


if __name__ == "__main__":
    main()
