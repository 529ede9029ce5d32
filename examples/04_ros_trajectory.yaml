header:
  stamp:
    sec: 1718000000
    nanosec: 125000000
  frame_id: panda_link0
joint_names:
- panda_joint1
- panda_joint2
points:
- positions:
  - 0.2
  - 0.0
  velocities:
  - 0.0
  - -0.4
  accelerations:
  - 1.0
  - 0.0
  effort: []
  time_from_start:
    sec: 0
    nanosec: 0
- positions:
  - 0.28906250000000006
  - -0.19375
  velocities:
  - 0.290625
  - -0.35000000000000003
  accelerations:
  - 0.22499999999999998
  - 0.3
  effort: []
  time_from_start:
    sec: 0
    nanosec: 500000000
- positions:
  - 0.547900390625
  - -0.255859375
  velocities:
  - 0.4541015625
  - 0.38125
  accelerations:
  - 0.703125
  - 1.875
  effort: []
  time_from_start:
    sec: 1
    nanosec: 250000000
- positions:
  - 1.4000000000000004
  - 0.8
  velocities:
  - 2.4
  - 2.8000000000000003
  accelerations:
  - 5.4
  - 4.8
  effort: []
  time_from_start:
    sec: 2
    nanosec: 0
---
