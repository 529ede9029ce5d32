"""01: a control loop. A 2-joint spline through three waypoints, a fake plant that lags its
reference, and the time scaler slowing the motion down when the tracking error grows.
Mirrored in 01_control_loop.{rs,c,cpp}: all four print the same line."""

import numpy as np

import trajscale as ts

times = np.array([0.0, 1.0, 2.0])  # [s]
points = np.array([[0.0, 0.0], [0.5, 1.0], [1.0, 0.0]])  # 3 waypoints x 2 joints [rad]
policy = ts.SemiConstant(e1=0.5, e2=10.0, speedup=1.05, slowdown=0.77)  # errors in %
scaler = ts.TimeScaler(2.0, 0.05, policy)  # nominal duration 2 s, a check every 50 ms
tracking = ts.TrackingScaler(ts.Spline(times, points), scaler, ts.JointError(scale=0.1))  # % of 0.1 rad

q, t = np.zeros(2), 0.0
while True:
    q_ref, dq_ref, ddq_ref = tracking.update(t, q)  # send these to your controller
    if tracking.finished:
        break
    q += 0.05 * (q_ref - q)  # fake plant: a lagging follower; read the measured joints here
    t += 0.001  # 1 kHz

print(f"finished after {t:.3f} s (travel time {tracking.travel_time:.3f} s, nominal 2 s), q = ({q[0]:.3f}, {q[1]:.3f})")
