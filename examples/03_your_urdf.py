"""03: your robot, from its URDF. Loads any URDF (default: the shipped Panda's file; pass your own:
``python examples/03_your_urdf.py my_robot.urdf [TOOL_FRAME]``), evaluates its dynamics, turns a
5 cm circle of the tool into a joint path by inverse kinematics, and runs the scaler on it with the
error measured at the tool, in millimetres (docs/robots.md)."""

import sys

import numpy as np

import trajscale as ts
from trajscale import robots

urdf = sys.argv[1] if len(sys.argv) > 1 else robots.DATA / "panda.urdf"
# The tool frame: given, else the Panda's TCP for its file, else the default rule (docs/robots.md),
# which warns in one line when other links are as far from the root.
tool = sys.argv[2] if len(sys.argv) > 2 else None if len(sys.argv) > 1 else "panda_hand_tcp"
robot = robots.load(urdf, tool_frame=tool)  # a file; robots.load("panda") loads a shipped robot by name
frame = robot.tool_frame
lower, upper = robot.position_limits
q0 = 0.5 * (lower + upper)  # mid-range: away from the joint limits
print(f"{robot.name}: {robot.dof} joints ({', '.join(robot.joint_names)}), tool frame {frame}")

# Dynamics [N·m] (gravity along -z), as Pinocchio computes them.
gravity = robot.gravity(q0)
tau = robot.inverse_dynamics(q0, np.zeros(robot.dof), np.ones(robot.dof))
inertia = robot.mass_matrix(q0)
print(f"gravity torques at mid-range: {np.array2string(gravity, precision=2)}")
assert np.allclose(tau, inertia @ np.ones(robot.dof) + gravity)  # RNEA = M(q)·ddq + g(q) at rest

# A tool circle [m] → a joint spline through inverse kinematics.
centre = robot.frame_position(q0, frame) + [0.0, 0.05, 0.0]
times, points = robots.circle(centre, radius=0.05, normal=[0, 0, 1], duration=2.0)
path = robot.cartesian_path(points, times, q0, frame)
on_circle = max(np.linalg.norm(robot.frame_position(path.eval(s)[0], frame) - p) for s, p in zip(times, points))
print(f"joint path through {len(times)} tool points, tool within {on_circle * 1e3:.2g} mm of the circle")

# The scaler, with the error measured at the tool [% of 1 mm]; a fake plant that lags its reference.
policy = ts.SemiConstant(e1=50.0, e2=400.0, speedup=1.05, slowdown=0.77)  # errors 0.5 mm and 4 mm
tracking = ts.TrackingScaler(path, ts.TimeScaler(2.0, 0.05, policy), ts.TaskError(robot.frame_point(frame), 0.001))
q, t = path.eval(0.0)[0].copy(), 0.0
while True:
    q_ref, _, _ = tracking.update(t, q)
    if tracking.finished:
        break
    q += 0.05 * (q_ref - q)  # read the measured joints here
    t += 0.001
print(f"finished after {t:.3f} s (travel time {tracking.travel_time:.3f} s, nominal 2 s)")
