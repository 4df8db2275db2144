name: drop_grid
description: >
  Fig. 9.8's drop grid: the 0.5 m drop over the radial spring (500, 632.8, 800 N/m) and
  damper (0, 5, 10, 20 N s/m); the heat map shows the minimum leg radius (0.16 m is the stop),
  panels.png the leg radius of every pair against time, as fig. 9.8 draws it.
base: ../drop_ks632_kd15.yaml
axes:
  - {key: controller.phases.0.radial.ks, values: [500, 632.8, 800]}
  - {key: controller.phases.0.radial.kd, values: [0, 5, 10, 20]}
metrics: [min_leg_radius_m, peak_grf_n, peak_virtual_force_n, body_ground_contact]
plot: {metric: min_leg_radius_m, x: controller.phases.0.radial.ks, y: controller.phases.0.radial.kd, panels: true_r}
