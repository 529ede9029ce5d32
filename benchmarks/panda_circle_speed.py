"""Speed of the Panda circle closed loop (``panda_circle``, run ``semi_constant``) against MuJoCo
and Pinocchio loops in the same process: 1 kHz computed-torque control on the shipped Panda URDF
(``python/trajscale/data/robots/panda.urdf``), the error-based scaler in the loop, the error
measured at the tool in mm.

Engines, each on the same URDF, controller law and scaler:

(a) trajscale: the whole run in Rust (``trajscale.simulate``), the plant integrated by the
    default (``[sim] integrator = "auto"``: the Rosenbrock method with implicit joint damping
    and error-controlled steps, the plant having friction), by RK4 (``"rk4"``, substeps
    ``"auto"``: 2 steps per period here), by the two-stage Rosenbrock method at one step per
    period (``"ros2"``, ``substeps = 1``: 2 passes per tick, 3e-6 rad from the converged trace) and
    by semi-implicit Euler with implicit joint damping (``"implicit_euler"``); viscous and smoothed
    Coulomb friction in the plant;
(b) MuJoCo (``mujoco`` from PyPI) stepping the URDF at 1 ms with ``implicitfast`` and with
    ``RK4``, the controller written in Python (computed torque on MuJoCo's own ``M(q)`` and
    bias, triple pole at 10 rad/s, clamped integral, torque limits), the same trajscale scaler
    called each tick with the tool point from MuJoCo's kinematics; the viscous friction as
    MuJoCo joint damping (no Coulomb friction: MuJoCo's dry friction is a constraint, not the
    same model);
(c) Pinocchio (``pin``): the same Python controller on ``crba``/``nonLinearEffects``, the plant
    integrated by RK4 in Python on ``aba`` with the scenario's viscous and smoothed Coulomb
    friction, the tool point from ``updateFramePlacement``.

Reported: simulated seconds per wall second (× real time), best of ``--repeat``, and trajscale's
default over each row (its whole run, then its loop only). trajscale's rows time a cold run: the
scenario loaded anew and the inverse kinematics of its path included; the row "loop only" is the difference
between the run and the same run held 10 s longer at its end pose, the loop's own cost per tick
(exact for RK4's fixed steps; for ``auto``, whose error control may take longer steps at rest than
in motion, a bound from above on the loop's speed). The Python loops run ``--python-seconds`` of the motion
(their cost per tick does not depend on how far the motion is).
Usage: ``python benchmarks/panda_circle_speed.py [--repeat 3] [--python-seconds 2] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import trajscale as ts
from trajscale import robots, scenario

RUN = "semi_constant"


def ours(repeat: int, integrator: str, substeps: object = "auto", extra_time: float = 0.0) -> dict:
    """A cold run, as ``trajscale run`` pays it: the scenario loaded anew (so nothing it caches,
    such as the inverse kinematics of its path, is reused), then simulated, best of ``repeat``."""
    overrides = {"sim.integrator": integrator, "sim.substeps": substeps}
    if extra_time:
        overrides["sim.extra_time"] = extra_time
    ts.simulate(scenario.builtin("panda_circle"), RUN, overrides)  # warm-up
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        trace = ts.simulate(scenario.builtin("panda_circle"), RUN, overrides)
        best = min(best, time.perf_counter() - start)
    simulated = float(trace.t[-1])
    return {"simulated_s": simulated, "wall_s": best, "ticks": len(trace.t), "max_error_mm": trace.summary["max_error"]}


def loop_only(short: dict, repeat: int, integrator: str, substeps: object = "auto", extra_time: float = 10.0) -> dict:
    """The loop's own cost: the same run as ``short`` (a row of :func:`ours`) with ``extra_time``
    more seconds held at the end, minus ``short`` (the scenario's loading and the inverse
    kinematics of its path cancel out)."""
    long = ours(repeat, integrator, substeps, extra_time)
    ticks = long["ticks"] - short["ticks"]
    return {"simulated_s": ticks * 1e-3, "wall_s": long["wall_s"] - short["wall_s"], "ticks": ticks}


class Loop:
    """The Python controller and the trajscale scaler, shared by the MuJoCo and Pinocchio loops."""

    def __init__(self, model, n: int):
        loaded = scenario.builtin("panda_circle")
        self.settings = scenario.settings(loaded, RUN)
        self.path = loaded.joint_path(RUN)
        self.dt = self.settings["sim"]["dt"]
        omega = self.settings["controller"]["omega"]
        self.kp, self.kd, self.ki = 3 * omega**2, 3 * omega, omega**3
        self.limit = self.settings["controller"]["integral_limit"]
        self.torque_limits = np.asarray(model.torque_limits)
        self.tool = self.settings["robot"].get("tool_frame") or model.tool_frame
        self.model, self.n = model, n
        friction = self.settings["plant"]["friction"]
        self.viscous, self.coulomb, self.smoothing = np.asarray(friction["viscous"]), np.asarray(friction["coulomb"]), friction["smoothing"]

    def scaler(self):
        sc = self.settings["scaler"]
        p = sc["policy"]
        policy = ts.SemiConstant(p["e1"], p["e2"], p["speedup"], p["slowdown"])
        timer = ts.TimeScaler(self.path.duration, sc["t_check"], policy, initial_check=sc["initial_check"])
        return ts.TrackingScaler(self.path, timer, ts.TaskError(self.model.frame_point(self.tool), 0.1))

    def torque(self, mass, bias, q, dq, reference, integral):
        """Computed torque, clamped; returns (tau, integral)."""
        q_ref, dq_ref, ddq_ref = reference
        e, de = q_ref - q, dq_ref - dq
        integral = np.clip(integral + e * self.dt, -self.limit, self.limit)
        tau = mass @ (ddq_ref + self.kd * de + self.kp * e + self.ki * integral) + bias
        return np.clip(tau, -self.torque_limits, self.torque_limits), integral


def best_of(repeat: int, once) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        once()
        best = min(best, time.perf_counter() - start)
    return best


def mujoco_loop(seconds: float, repeat: int, integrator: str) -> dict:
    import mujoco

    model = robots.load("panda")
    m = mujoco.MjModel.from_xml_path(model.urdf_path)
    loop = Loop(model, m.nv)
    m.opt.timestep = loop.dt
    m.opt.integrator = {"rk4": mujoco.mjtIntegrator.mjINT_RK4, "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}[integrator]
    m.dof_damping[:] = loop.viscous
    n = m.nv
    # MuJoCo merges the fixed links into panda_link7: the tool point is at a fixed offset there.
    link7 = m.body("panda_link7").id
    q0 = np.zeros(n)
    p7, ptool = model.frame_position(q0, "panda_link7"), model.frame_position(q0, loop.tool)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    offset = d.xmat[link7].reshape(3, 3).T @ (ptool - p7)
    ticks = int(round(seconds / loop.dt))

    def once():
        scaler = loop.scaler()
        d = mujoco.MjData(m)
        d.qpos[:] = loop.path.eval(0.0)[0]
        integral, mass = np.zeros(n), np.zeros((n, n))
        for k in range(ticks):
            mujoco.mj_forward(m, d)
            point = d.xpos[link7] + d.xmat[link7].reshape(3, 3) @ offset
            reference = scaler.update(k * loop.dt, d.qpos.copy(), point)
            mujoco.mj_fullM(m, d, mass)
            d.qfrc_applied[:], integral = loop.torque(mass, d.qfrc_bias, d.qpos, d.qvel, reference, integral)
            mujoco.mj_step(m, d)

    return {"simulated_s": seconds, "wall_s": best_of(repeat, once), "ticks": ticks, "version": mujoco.__version__}


def pinocchio_loop(seconds: float, repeat: int) -> dict:
    import pinocchio as pin

    model = robots.load("panda")
    pm = pin.buildModelFromUrdf(model.urdf_path)
    data = pm.createData()
    loop = Loop(model, pm.nv)
    tool = pm.getFrameId(loop.tool)
    ticks, h = int(round(seconds / loop.dt)), loop.dt

    def acc(q, v, tau):
        return pin.aba(pm, data, q, v, tau - loop.viscous * v - loop.coulomb * np.tanh(v / loop.smoothing))

    def once():
        scaler = loop.scaler()
        q, v = loop.path.eval(0.0)[0].copy(), np.zeros(pm.nv)
        integral = np.zeros(pm.nv)
        for k in range(ticks):
            pin.framesForwardKinematics(pm, data, q)
            point = data.oMf[tool].translation.copy()
            reference = scaler.update(k * h, q.copy(), point)
            mass = pin.crba(pm, data, q)
            mass = np.triu(mass) + np.triu(mass, 1).T
            bias = pin.nonLinearEffects(pm, data, q, v)
            tau, integral = loop.torque(mass, bias, q, v, reference, integral)
            k1q, k1v = v, acc(q, v, tau)
            k2q, k2v = v + 0.5 * h * k1v, acc(q + 0.5 * h * k1q, v + 0.5 * h * k1v, tau)
            k3q, k3v = v + 0.5 * h * k2v, acc(q + 0.5 * h * k2q, v + 0.5 * h * k2v, tau)
            k4q, k4v = v + h * k3v, acc(q + h * k3q, v + h * k3v, tau)
            q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
            v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)

    return {"simulated_s": seconds, "wall_s": best_of(repeat, once), "ticks": ticks, "version": pin.__version__}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--python-seconds", type=float, default=2.0, help="simulated time of the Python loops [s]")
    ap.add_argument("--json", action="store_true", help="print the numbers as JSON")
    args = ap.parse_args()
    # (row name, integrator, substeps): the default, the previous default, and the two cheap choices.
    engines = [
        ("trajscale auto", "auto", "auto"),
        ("trajscale rk4", "rk4", "auto"),
        ("trajscale ros2, 1 step", "ros2", 1),
        ("trajscale implicit_euler", "implicit_euler", "auto"),
    ]
    rows = {name: ours(args.repeat, integrator, substeps) for name, integrator, substeps in engines}
    for name, integrator, substeps in engines[:3]:
        rows[f"{name}, loop only"] = loop_only(rows[name], args.repeat, integrator, substeps)
    for name, run in [
        ("mujoco implicitfast", lambda: mujoco_loop(args.python_seconds, args.repeat, "implicitfast")),
        ("mujoco rk4", lambda: mujoco_loop(args.python_seconds, args.repeat, "rk4")),
        ("pinocchio rk4", lambda: pinocchio_loop(args.python_seconds, args.repeat)),
    ]:
        try:
            rows[name] = run()
        except ImportError as e:
            rows[name] = {"missing": str(e)}
    for row in rows.values():
        if "wall_s" in row:
            row["real_time_factor"] = row["simulated_s"] / row["wall_s"]
            row["us_per_tick"] = row["wall_s"] / row["ticks"] * 1e6
    whole, loop = rows["trajscale auto"], rows["trajscale auto, loop only"]
    for row in rows.values():
        if "wall_s" in row:
            row["auto_whole_over_this"] = whole["real_time_factor"] / row["real_time_factor"]
            row["auto_loop_over_this"] = loop["real_time_factor"] / row["real_time_factor"]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"Panda circle closed loop ({RUN}, 1 kHz computed torque, scaler in the loop), best of {args.repeat};")
    print("the last two columns: trajscale's default (whole run; loop only) over this row, in × real time:")
    for name, row in rows.items():
        if "wall_s" not in row:
            print(f"  {name:34s} not installed ({row['missing']})")
            continue
        version = f" {row['version']}" if "version" in row else ""
        print(
            f"  {name + version:34s} {row['real_time_factor']:8.1f}x real time, {row['us_per_tick']:7.2f} µs per tick,"
            f" {row['auto_whole_over_this']:6.2f}x {row['auto_loop_over_this']:6.2f}x"
        )


if __name__ == "__main__":
    main()
