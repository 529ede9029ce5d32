"""02: the governed rate. 01's motion, with a rate acceleration and jerk bound, so that the reference
stays smooth when the rate changes; an operator override of 0.8, joint-velocity caps that are never
exceeded, and a pause from 1.0 s to 1.5 s that comes to rest on the path and resumes
(docs/smooth-scaling.md). Mirrored in 02_governed_rate.{rs,c}; 02_governed_rate.cpp puts the same
calls in a ros2_control-shaped controller."""

import sys

import numpy as np

import trajscale as ts

CAP = 0.8  # joint velocity limit [rad/s]
times = np.array([0.0, 1.0, 2.0])  # [s]
points = np.array([[0.0, 0.0], [0.5, 1.0], [1.0, 0.0]])  # 3 waypoints x 2 joints [rad]
policy = ts.SemiConstant(e1=0.5, e2=10.0, speedup=1.05, slowdown=0.77)
scaler = ts.TimeScaler(2.0, 0.05, policy, rate_accel=2.0, rate_jerk=20.0)  # |s̈| ≤ 2 /s, |s⃛| ≤ 20 /s²
tracking = ts.TrackingScaler(ts.Spline(times, points), scaler, ts.JointError(scale=0.1))
tracking.set_caps(joint_velocity=np.array([CAP, CAP]))  # before the motion: it allocates
tracking.set_override(0.8)  # the operator's speed slider, in [0, 1]; may change at any time

q, dq_last = np.zeros(2), np.zeros(2)
fastest, largest_step, still = 0.0, 0.0, 0.0  # [rad/s], [rad/s per tick], [s]
for k in range(20_000):
    t = k * 1e-3  # 1 kHz
    if k == 1000:
        tracking.pause()  # brakes along the jerk-limited profile and holds on the path
    if k == 1500:
        tracking.resume()
    q_ref, dq_ref, ddq_ref = tracking.update(t, q)
    fastest = max(fastest, np.abs(dq_ref).max())
    largest_step = max(largest_step, np.abs(dq_ref - dq_last).max())
    still += 1e-3 if tracking.rate == 0.0 else 0.0
    dq_last = dq_ref
    if tracking.finished:
        break
    q += 0.05 * (q_ref - q)  # fake plant: a lagging follower

print(f"finished after {t:.3f} s (travel time {tracking.travel_time:.3f} s), largest |dq_ref| {fastest:.3f} rad/s "
      f"(cap {CAP}), largest dq_ref step {largest_step:.4f} rad/s, at rest {still:.3f} s")
sys.exit(0 if tracking.finished and fastest <= CAP + 1e-9 else 1)
