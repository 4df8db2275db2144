# baleka fit thesis_rig.fit.yaml
# Apply it with model.calibration: <this file> (or copy it to calibrations/NAME.yaml and give NAME).
name: thesis_rig
fit_file: thesis_rig.fit.yaml
objective: {start: 777.7547018534354, best: 187.2143408259654, per_dof: 20.801593425107267}  # sum of squared residuals over sigma, priors included
residuals: 17
values:
  drive.peak_current_a: 60
  drive.kt_nm_per_a: 0.07456993211859662
  model.guide_friction_n: 0.7169853115081787
  model.motor_friction_nm: 0
  model.knee_friction_nm: 0.1187264809503484
  model.knee_damping_nm_s: 0.07439986837202278
  model.motor_damping_nm_s: 0.0005421871304512013
  drive.encoder_noise_counts: 0.5004674093224186
physics:  # the settings it was fitted under
  physics.preset: accurate
  physics.timestep_s: 0.0002
  physics.integrator: euler
  physics.cone: elliptic
  physics.solver: newton
  physics.iterations: 100
  physics.tolerance: 1e-08
  physics.contact_timeconst_s: 0
  physics.loop_timeconst_steps: 2
parameters:
  drive.peak_current_a: {value: 60, sigma: 2.9999999999999982, start: 60, lo: 30, hi: 60, prior: {value: 60, sigma: 3, pull: 0}}
  drive.kt_nm_per_a: {value: 0.07456993211859662, sigma: 0.0011479524426833286, start: 0.08, lo: 0.06, hi: 0.09, prior: {value: 0.08, sigma: 0.004, pull: -1.358}}
  model.guide_friction_n: {value: 0.7169853115081787, sigma: 0.19963275003628547, start: 0.66, lo: 0, hi: 20, prior: {value: 0.66, sigma: 0.2, pull: 0.285}}
  model.motor_friction_nm: {value: 0, sigma: 0.4768815257849125, start: 0, lo: 0, hi: 1}
  model.knee_friction_nm: {value: 0.1187264809503484, sigma: 0.5841747522624717, start: 0, lo: 0, hi: 1}
  model.knee_damping_nm_s: {value: 0.07439986837202278, sigma: 0.024967062234421793, start: 0, lo: 0, hi: 0.5}
  model.motor_damping_nm_s: {value: 0.0005421871304512013, sigma: 0.0098870199020679, start: 0, lo: 0, hi: 0.2, prior: {value: 0, sigma: 0.01, pull: 0.054}}
  drive.encoder_noise_counts: {value: 0.5004674093224186, sigma: 1.4399168260178008, start: 1, lo: 0.1, hi: 60}
correlations:
  - [1, 0, 0, 0, 0, 0, 0, 0]
  - [0, 1, -0.001, -0.007, 0.093, 0.074, -0.005, 0.002]
  - [0, -0.001, 1, 0.03, -0.033, -0.069, -0.004, 0.025]
  - [0, -0.007, 0.03, 1, -0.168, -0.906, -0.026, 0.969]
  - [0, 0.093, -0.033, -0.168, 1, -0.125, -0.174, -0.133]
  - [0, 0.074, -0.069, -0.906, -0.125, 1, -0.174, -0.937]
  - [0, -0.005, -0.004, -0.026, -0.174, -0.174, 1, 0.172]
  - [0, 0.002, 0.025, 0.969, -0.133, -0.937, 0.172, 1]
targets:
  - {scenario: jump, series: data/table_e1.csv, chi2_start: 579.2395009394147, chi2_best: 10.59761115963705, offset_s: -0.015049999999999973, rms_body_z: 0.010851324117686207}
  - {scenario: force, chi2_start: 23.04815585927778, chi2_best: 0.07678249838164262, force_gradient_n_per_m: 186.37128965194736}
  - {scenario: circle, chi2_start: 175.46704505474304, chi2_best: 174.6129720311198, rho_x: 0.9991671016574807, rho_y: 0.9979439958230336, max_tracking_error_m: 0.011507757000769359}
warnings:
  - "model.knee_friction_nm: barely constrained (sigma 0.5841747522624717 over a range of 1)"
  - "model.motor_friction_nm and drive.encoder_noise_counts: correlation 0.969, the data can hardly tell them apart"
