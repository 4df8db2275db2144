name: current_tracking
description: >
  Current tracking (thesis 9.7): leg in the air on the held body, radial spring 300 N/m; the
  set-point steps from 0.30 to 0.36 m at 0.5 s and back at 1.0 s. The drive's current at the
  end of every control period against its command (the thesis saw one sample of delay and no
  steady-state error). Thesis law, drives at AMC's defaults.
duration_s: 1.5
initial: {r_m: 0.30, hip_height_m: 0.6, body_locked: true}
controller:
  law: thesis
  table: custom
  phases:
    - {name: hold, radial: {ks: 300, kd: 10}, tangential: {ks: 300, kd: 10}, r_cmd: 0.30}
events:
  - {t_s: 0.5, type: set, key: controller.phases.0.r_cmd, value: 0.36}
  - {t_s: 1.0, type: set, key: controller.phases.0.r_cmd, value: 0.30}
metrics: {hops: false, current_tracking: true}
expect:
  current_tracking_error_pct: {min: 0, max: 5}  # within one control period: under 5 % of the command
perturbations:
  - name: weak current loop (Kp, Ki / 20)
    set: {drive.kp: 0.01385, drive.ki: 0.0131}
