name: hops_cutout
description: >
  Back-to-back high-energy jumps ending in a drive cut-out (thesis appendix E, fig. E.1): the
  continuous hop of hops_continuous with drives whose peak time is 0.1 s and foldback 0.5 s
  (instead of AMC's 2 s / 10 s) and a cut-out that trips when the demand stays above the
  folded limit for 20 ms. The repeated 58 A launches fold the limit down until a launch
  trips it; the bridge stays off. Firmware law.
duration_s: 5.0
initial: {r_m: 0.25, foot_clearance_m: 0.0}
drive: {peak_time_s: 0.1, foldback_time_s: 0.5, cutout: true, cutout_trip_time_s: 0.02}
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
events:
  - {t_s: 0.5, type: trigger}
expect:
  drive_faults: {min: 2, max: 2}
  apex_height_m: {value: 0.19895, tol_pct: 5}
perturbations:
  - name: no cut-out
    set: {drive.cutout: false}
