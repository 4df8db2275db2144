name: sweep_bad
base: tiny.yaml
axes:
  - {key: controller.phases.0.radial.ks, values: [400]}
metrics: [min_leg_radius_m, no_such_metric]
