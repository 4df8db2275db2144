name: spring_damper_ks200
description: >
  Virtual spring-damper test (thesis 9.3): body held with the foot clear of the floor (hip at
  0.6 m), radial spring 200 N/m with no damping, arc spring-damper 300 N/m / 10 N s/m, leg
  released 0.13 m beyond its 0.30 m set-point as in the thesis. Thesis law (ki = 0: the laws
  differ only in the arc rate). Drives at AMC's defaults.
duration_s: 1.5
initial: {r_m: 0.43, hip_height_m: 0.6, body_locked: true}
controller:
  law: thesis
  table: custom
  phases:
    - {name: hold, radial: {ks: 200, kd: 0}, tangential: {ks: 300, kd: 10}, r_cmd: 0.30}
metrics: {hops: false, oscillation: true}
expect:
  natural_frequency_rad_s: {value: 20.484, tol_pct: 5}
  min_leg_radius_m: {value: 0.17791, tol_pct: 5}
perturbations:
  - name: ks halved
    set: {controller.phases.0.radial.ks: 100}
