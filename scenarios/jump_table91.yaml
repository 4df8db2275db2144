name: jump_table91
description: >
  Jump test (thesis 9.5): table 9.1's phases - stance (632.8 N/m, r 0.25), decompression
  launch (1726.6 N/m, r 0.40), flight from r >= 0.38 (632.8 N/m, r 0.30), compliant landing -
  on the final firmware's law (the robot's; its k_s = 0.1 makes the arc spring of 400 act as
  40). Trigger at 0.6 s after the crouch settles. Drives at AMC's defaults (60 A peak, 30 A
  continuous, 2 s / 10 s foldback, no cut-out); the 58 A firmware clamp saturates the launch.
duration_s: 3.0
initial: {r_m: 0.217, foot_clearance_m: 0.0}
controller: {law: firmware, table: thesis_jump}
render: {thesis_jump_video: true}
events:
  - {t_s: 0.0, type: set, key: controller.phases.*.tangential.scale, value: 0.1}
  - {t_s: 0.6, type: trigger}
expect:
  apex_height_m: {value: 0.40321, tol_pct: 5}
  peak_virtual_force_n: {value: 307.54, tol_pct: 5}
  launch_duration_s: {value: 0.115, tol_pct: 5}
  recovery_time_s: {value: 0.1198, tol_pct: 10}  # whole control periods: 5 % is less than one
  landing_min_leg_radius_m: {value: 0.17392, tol_pct: 5}
  peak_current_cmd_a: {value: 57.999, tol_pct: 5}
perturbations:
  - name: peak current 30 A
    set: {drive.peak_current_a: 30}
