"""04: a ROS 2 trajectory into the scaler, without ROS. Reads a trajectory_msgs/JointTrajectory as
``ros2 topic echo --once --full-length /joint_trajectory_controller/joint_trajectory`` prints it
(04_ros_trajectory.yaml; pass your own file as the argument), follows it with the governed rate and
reports the speed-scaling factor a joint_trajectory_controller would take (docs/ros2.md)."""

import sys
from pathlib import Path

import numpy as np

import trajscale as ts
from trajscale import ros

source = sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_suffix(".yaml")
trajectory = ros.read_joint_trajectory(source)  # a bad field raises an error naming it: points[3].positions
path = trajectory.path()  # through every point, with its velocities and accelerations where given
print(f"{trajectory.dof} joints ({', '.join(trajectory.joint_names)}), {len(trajectory.time_from_start)} points, {trajectory.duration} s")

policy = ts.Hyperbolic(e_ok=2.0, min_factor=0.2, max_factor=1.0)  # factor 2 % / error, in [0.2, 1]
scaler = ts.TimeScaler(path.duration, 0.01, policy, mode="absolute", rate_accel=2.0, rate_jerk=20.0)
tracking = ts.TrackingScaler(path, scaler, ts.JointError(scale=0.05))  # % of 0.05 rad

q, factors = path.eval(0.0)[0].copy(), {}
for k in range(20_000):
    t = k * 1e-3  # 1 kHz
    q_ref, dq_ref, ddq_ref = tracking.update(t, q)  # or send the factor to the controller:
    if k % 500 == 0:
        factors[t] = tracking.speed_factor(percent=True)  # control_msgs/SpeedScalingFactor [%]
    if tracking.finished:
        break
    q += np.clip(q_ref - q, -0.002, 0.002)  # fake drive: at most 2 rad/s, so it falls behind

print(f"finished after {t:.3f} s (planned {trajectory.duration} s); the factor [%] " + ", ".join(f"{f:.0f} at {s:g} s" for s, f in factors.items()))
