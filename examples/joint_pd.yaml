name: joint_pd
description: >
  The example joint-space PD controller (examples/joint_pd_controller.cpp, and its Python twin
  examples/python_joint_pd.py) holding the leg at r = 0.32 m with the body held 0.6 m up,
  released from r = 0.28 m.
duration_s: 1.0
initial: {r_m: 0.28, hip_height_m: 0.6, body_locked: true}
controller:
  name: joint_pd
  params: {r: 0.32, kp: 20, kd: 0.4}
metrics: {hops: false}
