name: force_calibration
description: >
  Force control calibration (thesis 9.2): foot on the floor at r = 0.30 m, body held, radial
  spring 200 N/m; the set-point steps 0.05, 0.10 and 0.15 m past the contact every second and
  the true ground reaction force is fitted against the offset (thesis: estimated 200 N/m,
  load cell 185.54 N/m, offset -5.0 N). Thesis law.
duration_s: 4.0
initial: {r_m: 0.30, foot_clearance_m: 0.0, body_locked: true}
controller:
  law: thesis
  table: custom
  phases:
    - {name: hold, radial: {ks: 200, kd: 10}, tangential: {ks: 400, kd: 5}, r_cmd: 0.30}
events:
  - {t_s: 1.0, type: set, key: controller.phases.0.r_cmd, value: 0.35}
  - {t_s: 2.0, type: set, key: controller.phases.0.r_cmd, value: 0.40}
  - {t_s: 3.0, type: set, key: controller.phases.0.r_cmd, value: 0.45}
metrics: {hops: false, force_calibration: true}
expect:
  force_gradient_n_per_m: {value: 199.94, tol_pct: 5}
  force_offset_n: {value: 3.22, tol_abs: 0.5}
perturbations:
  - name: ks halved
    set: {controller.phases.0.radial.ks: 100}
