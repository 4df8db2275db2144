name: drop_ks632_kd15
description: >
  Drop test (thesis 9.4, fig. 9.8): released with the foot 0.5 m above the floor onto a radial
  spring of 632.8 N/m and 15 N s/m (set-point r = 0.30 m, arc 400 / 5), thesis law. Drives at
  AMC's defaults. The rest of the fig. 9.8 grid: baleka run with --set
  controller.phases.0.radial.ks=K --set controller.phases.0.radial.kd=D.
duration_s: 1.5
initial: {r_m: 0.30, foot_clearance_m: 0.5}
controller:
  law: thesis
  table: custom
  phases:
    - {name: hold, radial: {ks: 632.8, kd: 15}, tangential: {ks: 400, kd: 5}, r_cmd: 0.30}
metrics: {hops: true}
