name: drop_ks800_kd0
description: >
  Drop test (thesis 9.4, fig. 9.8): released with the foot 0.5 m above the floor onto a radial
  spring of 800 N/m and 0 N s/m (set-point r = 0.30 m, arc 400 / 5), thesis law. Drives at
  AMC's defaults. The rest of the fig. 9.8 grid: baleka run with --set
  controller.phases.0.radial.ks=K --set controller.phases.0.radial.kd=D.
duration_s: 1.5
initial: {r_m: 0.30, foot_clearance_m: 0.5}
controller:
  law: thesis
  table: custom
  phases:
    - {name: hold, radial: {ks: 800, kd: 0}, tangential: {ks: 400, kd: 5}, r_cmd: 0.30}
metrics: {hops: true}
expect:
  peak_virtual_force_n: {value: 114.95, tol_pct: 5}
  peak_grf_n: {value: 686.47, tol_pct: 5}
  min_leg_radius_m: {value: 0.15619, tol_pct: 5}
perturbations:
  - name: ks halved
    set: {controller.phases.0.radial.ks: 400}
