name: square_d30mm
description: >
  Square tracking (thesis 9.8.2): the firmware's square (x -0.1..0.1 m, y -0.45..-0.25 m,
  5 s a side) on a leg whose motors are 30 mm apart, while the controller assumes them
  coaxial: the simplified kinematics distort the path, by about 0.01 m on the near edge (the
  thesis's 0.01 m is on the far edge, r 0.45-0.461 m, where it is the knees' stop:
  docs/fidelity.md), and the far edge is out of reach, clipped to r = 0.45 m. ks 800 / kd 20,
  Ki 500 on
  the thesis law (the firmware's two-sample "integral" at Ki 500 goes unstable in this
  frictionless model; see docs/fidelity.md); body held in the air.
duration_s: 21.0
model: {motor_spacing_m: 0.03}
initial: {r_m: 0.27, theta_rad: -0.38, hip_height_m: 0.7, body_locked: true}
controller:
  law: thesis
  table: custom
  phases:
    - {name: track, radial: {ks: 800, kd: 20, ki: 500}, tangential: {ks: 800, kd: 20, ki: 500}, r_cmd: 0.44}
trajectory: {type: square, half_width_m: 0.1, y_low_m: -0.45, y_high_m: -0.25, side_s: 5.0, start_s: 1.0}
metrics: {hops: false, tracking: true}
expect:
  max_tracking_error_m: {value: 0.035708, tol_pct: 5}
  clipped_points: {min: 1112, max: 1112}
  rho_x: {value: 0.99893, tol_pct: 5}
perturbations:
  - name: coaxial motors (d = 0)
    set: {model.motor_spacing_m: 0}
