name: free_swing
description: >
  The free swing: the experiment that measures the motors' own friction and the knees' stop,
  which the thesis's records cannot separate (docs/calibration.md, "What to measure next").
  The body held on its guide, every gain 0 (the drives hold 0 A), the leg on its extended stop
  let go at 0.2 rad: it swings about the hip as one rigid pendulum, so its frequency is the
  leg's m g l over its inertia, its knees never turn and its decay is the motor hinges' loss
  alone (Coulomb friction: a linear 4 T / K a cycle).
duration_s: 6
initial: {on_stop: true, theta_rad: 0.2, hip_height_m: 0.8, body_locked: true}
controller:
  law: thesis
  table: custom
  phases:
    - {name: let_go, radial: {ks: 0, kd: 0}, tangential: {ks: 0, kd: 0}, r_cmd: 0.30}
metrics: {hops: false, swing: true}
expect:
  swing_frequency_rad_s: {value: 5.442, tol_pct: 1}  # sqrt(K / I) of the rigid leg (test_model)
  swing_decay_rad_per_cycle: {min: 0, max: 0.002}
perturbations:
  - name: motor friction 0.005 N m
    set: {model.motor_friction_nm: 0.005}
