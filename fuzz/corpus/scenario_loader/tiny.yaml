name: tiny
description: a short drop for the command-line tests
duration_s: 0.4
initial: {r_m: 0.30, foot_clearance_m: 0.1}
controller:
  table: custom
  phases:
    - {name: hold, radial: {ks: 632.8, kd: 15}, tangential: {ks: 400, kd: 5}, r_cmd: 0.30}
metrics: {hops: false}
expect:
  min_leg_radius_m: {min: 0.15, max: 0.45}
