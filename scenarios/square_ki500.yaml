name: square_ki500
description: >
  Square tracking at Ki 500 (thesis 9.8.2: ks 800 with kd 10 and 20, Ki 500): the firmware's
  square (x -0.1..0.1 m, y -0.45..-0.25 m, 5 s a side) with ks 800 / kd 20 on both axes, on
  the final firmware's law (its two-sample "integral"; its k_s = 0.1 on the arc axis, as in
  all of sec. 9.8), on the model's coaxial motors. The far edge asks for r = 0.45-0.461 m,
  beyond the knees' stop. Body held in the air.
duration_s: 21.0
initial: {r_m: 0.26926, theta_rad: -0.3805, hip_height_m: 0.7, body_locked: true}  # the table's first point
controller:
  law: firmware
  table: custom
  phases:
    - {name: track, radial: {ks: 800, kd: 20, ki: 500}, tangential: {ks: 800, kd: 20, ki: 500, scale: 0.1}, r_cmd: 0.27}
trajectory: {type: square, half_width_m: 0.1, y_low_m: -0.45, y_high_m: -0.25, side_s: 5.0, start_s: 1.0}
metrics: {hops: false, tracking: true}
expect:
  rho_x: {min: -1, max: 0.9}  # unstable on the firmware law in this frictionless model (docs/fidelity.md)
  rho_y: {min: -1, max: 0.9}  # unstable on the firmware law in this frictionless model (docs/fidelity.md)
perturbations:
  - name: Ki 0
    set: {controller.phases.0.radial.ki: 0, controller.phases.0.tangential.ki: 0}
