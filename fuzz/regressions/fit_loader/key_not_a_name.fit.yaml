name: small
scenarios: [{name: base, file: base.yaml, set: {duration_s: 0.1}}]
parameters:
  - {key: model.guide_fricak_current_a, lo: 30, hi: 60, start: 60, log: true}
priors: [{key: model.guide_friction_n, value: 0.66, sigma: 0.2}]
targets:
  - {scenario: base, series: rec.csv, columns: {body_z: 0.01, r: 0.005}, relative: true,
     align: {event: start,!fit_offset_s: [-0.01, 0.01]}}
  - scenario: base
    metrics: [{name: min_leg_radius_m, value: 0.2, sigma:fps01}]
optimizer: {method: sbplx, max_evaluations: 10, global_samples: 2, starts: 2}
