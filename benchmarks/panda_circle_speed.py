"""Speed of the Panda circle closed loop (``panda_circle``, run ``semi_constant``): 1 kHz
computed-torque control, the plant integrated by RK4 (one step per period), the error-based
scaler in the loop, measured at the tool in mm.

Two engines in one script:

(a) trajscale: the whole run in Rust (``trajscale.simulate``), its URDF model for the plant
    and the controller, Coulomb and viscous friction in the plant;
(b) MuJoCo (``mujoco`` from PyPI) stepping the same URDF with ``mjINT_RK4`` at 1 ms, the same
    controller written in Python (computed torque on MuJoCo's own M(q) and bias, triple pole
    at 10 rad/s, clamped integral, torque limits), the same trajscale scaler called each tick
    with the tool point from MuJoCo's kinematics; the viscous friction as MuJoCo joint damping
    (no Coulomb friction: MuJoCo's dry friction is a constraint, not the same model).

Reported: simulated seconds per wall second (the real-time factor), best of ``--repeat``.
Usage: ``python benchmarks/panda_circle_speed.py [--repeat 3] [--mujoco-seconds 2]``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import trajscale as ts
from trajscale import robots, scenario

RUN = "semi_constant"


def ours(repeat: int) -> dict:
    loaded = scenario.builtin("panda_circle")
    ts.simulate(loaded, RUN)  # warm-up
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        trace = ts.simulate(loaded, RUN)
        best = min(best, time.perf_counter() - start)
    simulated = float(trace.t[-1])
    return {"simulated_s": simulated, "wall_s": best, "real_time_factor": simulated / best, "ticks": len(trace.t), "max_error_mm": trace.summary["max_error"]}


def mujoco_loop(seconds: float, repeat: int) -> dict:
    import mujoco

    loaded = scenario.builtin("panda_circle")
    settings = scenario.settings(loaded, RUN)
    model = robots.load("panda")
    urdf = model.urdf_path
    m = mujoco.MjModel.from_xml_path(urdf)
    m.opt.timestep = settings["sim"]["dt"]
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    m.dof_damping[:] = settings["plant"]["friction"]["viscous"]
    n = m.nv
    # MuJoCo merges the fixed links into panda_link7: the tool point is at a fixed offset there.
    tool = settings["robot"].get("tool_frame") or model.tool_frame
    link7 = m.body("panda_link7").id
    q0 = np.zeros(n)
    p7, ptool = model.frame_position(q0, "panda_link7"), model.frame_position(q0, tool)
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    mujoco.mj_forward(m, d)
    offset = d.xmat[link7].reshape(3, 3).T @ (ptool - p7)
    path = loaded.joint_path(RUN)
    sc = settings["scaler"]
    omega = settings["controller"]["omega"]
    kp, kd, ki, limit = 3 * omega**2, 3 * omega, omega**3, settings["controller"]["integral_limit"]
    tau_max = model.effort_limits
    best, ticks = np.inf, int(round(seconds / m.opt.timestep))
    for _ in range(repeat):
        policy = ts.SemiConstant(sc["e1"], sc["e2"], sc["speedup"], sc["slowdown"])
        scaler = ts.TrackingScaler(path, ts.TimeScaler(path.duration, sc["t_check"], policy, initial_check=sc["initial_check"]), ts.TaskError(model.frame_point(tool), 0.1))
        d = mujoco.MjData(m)
        d.qpos[:] = path.eval(0.0)[0]
        integral, mass = np.zeros(n), np.zeros((n, n))
        start = time.perf_counter()
        for k in range(ticks):
            t = k * m.opt.timestep
            mujoco.mj_forward(m, d)
            point = d.xpos[link7] + d.xmat[link7].reshape(3, 3) @ offset
            q_ref, dq_ref, ddq_ref = scaler.update(t, d.qpos.copy(), point)
            e, de = q_ref - d.qpos, dq_ref - d.qvel
            integral = np.clip(integral + e * m.opt.timestep, -limit, limit)
            mujoco.mj_fullM(m, d, mass)
            tau = mass @ (ddq_ref + kd * de + kp * e + ki * integral) + d.qfrc_bias
            d.qfrc_applied[:] = np.clip(tau, -tau_max, tau_max)
            mujoco.mj_step(m, d)
        best = min(best, time.perf_counter() - start)
    return {"simulated_s": seconds, "wall_s": best, "real_time_factor": seconds / best, "ticks": ticks, "mujoco": mujoco.__version__}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--mujoco-seconds", type=float, default=2.0, help="simulated time of the MuJoCo loop [s]")
    ap.add_argument("--json", action="store_true", help="print the numbers as JSON")
    args = ap.parse_args()
    a = ours(args.repeat)
    try:
        b = mujoco_loop(args.mujoco_seconds, args.repeat)
    except ImportError:
        b = None
    if args.json:
        print(json.dumps({"trajscale": a, "mujoco_python": b}, indent=2))
        return
    print(f"Panda circle closed loop ({RUN}, RK4 at 1 kHz, computed torque, scaler in the loop), best of {args.repeat}:")
    print(f"  (a) trajscale (Rust):          {a['simulated_s']:.3f} s simulated in {a['wall_s'] * 1e3:.1f} ms: {a['real_time_factor']:.0f}x real time ({a['wall_s'] / a['ticks'] * 1e6:.2f} µs per tick)")
    if b is None:
        print("  (b) MuJoCo: not installed (pip install mujoco)")
    else:
        print(f"  (b) MuJoCo {b['mujoco']} + Python controller: {b['simulated_s']:.3f} s simulated in {b['wall_s'] * 1e3:.1f} ms: {b['real_time_factor']:.1f}x real time ({b['wall_s'] / b['ticks'] * 1e6:.1f} µs per tick)")


if __name__ == "__main__":
    main()
