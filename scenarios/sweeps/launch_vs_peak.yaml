name: launch_vs_peak
description: >
  The launch spring against the drives' peak current for the highest jump: table 9.1's jump
  (firmware law) over the launch phase's radial spring and drive.peak_current_a.
base: ../jump_table91.yaml
axes:
  - {key: controller.phases.1.radial.ks, range: {from: 800, to: 2400, steps: 5}}
  - {key: drive.peak_current_a, values: [30, 40, 50, 60]}
metrics: [apex_height_m, peak_current_cmd_a, landing_min_leg_radius_m]
plot: {metric: apex_height_m, x: controller.phases.1.radial.ks, y: drive.peak_current_a}
