name: hops_continuous
description: >
  Consecutive jumps (thesis 9.6) with the continuous hop of the firmware's main.c.bak:
  thrust (1726 N/m, r 0.40) while triggered, catch at r >= 0.35 (650 N/m, r 0.35), crouch and
  re-trigger when r < 0.35. One guard is added to the catch: at least 0.15 s in it. Without
  it the leg's overshoot after the catch dips below 0.35 m in the air and thrusts mid-flight
  (hops_firmware_bak.yaml runs the logic exactly as written). Firmware law (k_s = 0.1).
  Drives at AMC's defaults. The hop-period metrics count the first seven hops, the seven
  consecutive jumps sec. 9.6 overlaid from the start.
duration_s: 5.0
initial: {r_m: 0.25, foot_clearance_m: 0.0}
controller:
  law: firmware
  table: custom
  initial_phase: idle
  phases:
    - {name: idle, radial: {ks: 650, kd: 15}, tangential: {ks: 300, kd: 10, scale: 0.1}, r_cmd: 0.30}
    - {name: thrust, radial: {ks: 1726, kd: 0}, tangential: {ks: 300, kd: 10, scale: 0.1}, r_cmd: 0.40}
    - {name: catch, radial: {ks: 650, kd: 15}, tangential: {ks: 300, kd: 10, scale: 0.1}, r_cmd: 0.35,
       on_entry_trigger: clear}
    - {name: crouch, radial: {ks: 650, kd: 15}, tangential: {ks: 300, kd: 10, scale: 0.1}, r_cmd: 0.25,
       on_entry_trigger: set}
  transitions:
    - {from: idle, to: thrust, when: [{var: trigger, value: 1}]}
    - {from: thrust, to: catch, when: [{var: r, value: 0.35}]}
    - {from: catch, to: crouch, when: [{var: r, cmp: "<", value: 0.35}, {var: seconds_in_phase, value: 0.15}]}
    - {from: crouch, to: thrust, when: [{var: trigger, value: 1}]}
metrics: {hops_counted: 7}
events:
  - {t_s: 0.5, type: trigger}
expect:
  apex_height_m: {value: 0.25603, tol_pct: 5}
  hop_period_s: {value: 0.52583, tol_pct: 5}
  peak_virtual_force_n: {value: 267.58, tol_pct: 5}
perturbations:
  - name: peak current 30 A
    set: {drive.peak_current_a: 30}
