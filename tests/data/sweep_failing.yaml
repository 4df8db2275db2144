name: sweep_failing
base: tiny.yaml
axes:
  - {key: initial.r_m, values: [0.30, 0.50]}
metrics: [min_leg_radius_m]
