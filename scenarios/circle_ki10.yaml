name: circle_ki10
description: >
  Circle tracking (thesis 9.8, table 9.2): the foot follows the firmware's circle (radius
  0.1 m about r = 0.35 m, 10 s a turn) with ks 800 / kd 20 on both axes and Ki = 10, on the
  final firmware's law (its two-sample "integral", which table 9.2's results came from;
  its k_s = 0.1 on the arc axis).
  Body held in the air.
duration_s: 18.0  # 4 s before the turn, the turn, 4 s after it (the thesis's log: rho_thesis_*)
initial: {r_m: 0.364, theta_rad: -0.2783, hip_height_m: 0.7, body_locked: true}  # the table's first point
controller:
  law: firmware
  table: custom
  phases:
    - {name: track, radial: {ks: 800, kd: 20, ki: 10}, tangential: {ks: 800, kd: 20, ki: 10, scale: 0.1}, r_cmd: 0.25}
trajectory: {type: circle, center_r_m: 0.35, radius_m: 0.1, period_s: 10.0, start_s: 4.0}
metrics: {hops: false, tracking: true}
expect:
  rho_x: {value: 0.99995, tol_pct: 5}
  rho_y: {value: 0.99865, tol_pct: 5}
  rms_tracking_error_m: {value: 0.0065303, tol_pct: 5}
perturbations:
  - name: ks halved
    set: {controller.phases.0.radial.ks: 400, controller.phases.0.tangential.ks: 400}
