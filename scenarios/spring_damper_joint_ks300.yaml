name: spring_damper_joint_ks300
description: >
  Joint spring-damper test (thesis 9.3.2, fig. 5.2): torsional springs of 300 (scaled by
  0.01: 3.0 N m/rad) on phi1 and phi2 about the angles of r = 0.30 m, body held in the
  air, released 0.13 m out as in the thesis. Thesis law.
duration_s: 1.5
initial: {r_m: 0.43, hip_height_m: 0.6, body_locked: true}
controller:
  law: thesis
  topology: joint
  table: custom
  phases:
    - {name: hold, radial: {ks: 300, kd: 0}, r_cmd: 0.30}
metrics: {hops: false, oscillation: true}
expect:
  natural_frequency_rad_s: {value: 31.896, tol_pct: 5}
perturbations:
  - name: ks halved
    set: {controller.phases.0.radial.ks: 150}
