name: drop_1000
description: >
  A design study at scale: the 0.5 m drop of fig. 9.8 over a 40 x 25 grid of radial spring
  (225 to 1200 N/m in steps of 25) and damper (0 to 24 N s/m), 2 s per point, 1,000 points,
  at physics.preset fast (heights and radii within 1 % of the fine reference, peak forces
  not: docs/physics.md). The heat map shows the minimum leg radius (0.16 m is the stop).
  scripts/bench_sweep.sh times it with 1 and 2 workers (README).
base: ../drop_ks632_kd15.yaml
set: {duration_s: 2.0, physics.preset: fast}
axes:
  - {key: controller.phases.0.radial.ks, range: {from: 225, to: 1200, steps: 40}}
  - {key: controller.phases.0.radial.kd, range: {from: 0, to: 24, steps: 25}}
metrics: [min_leg_radius_m, peak_grf_n, peak_virtual_force_n, body_ground_contact, hops]
plot: {metric: min_leg_radius_m, x: controller.phases.0.radial.ks, y: controller.phases.0.radial.kd}
