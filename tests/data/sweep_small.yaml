name: sweep_small
base: tiny.yaml
seed: 3
axes:
  - {key: controller.phases.0.radial.ks, values: [400, 632.8, 900]}
  - {key: bus.latency_jitter_us, random: {min: 0, max: 100, count: 2}}
metrics: [min_leg_radius_m, peak_grf_n]
plot: {metric: min_leg_radius_m, x: controller.phases.0.radial.ks, y: bus.latency_jitter_us, panels: true_r}
