# baleka fit thesis_rig.fit.yaml
# Apply it with model.calibration: <this file> (or copy it to calibrations/NAME.yaml and give NAME).
name: thesis_rig
fit_file: thesis_rig.fit.yaml
objective: {start: 139.22529816717528, best: 16.452934699170658, per_dof: 2.3504192427386656}  # sum of squared residuals over sigma, priors included
residuals: 15
values:
  drive.peak_current_a: 54.50779905576899
  drive.kt_nm_per_a: 0.07414598967609985
  model.guide_friction_n: 0.6929866910784038
  model.motor_friction_nm: 0.012720372899813811
  model.knee_friction_nm: 0.05321293845772744
  model.knee_damping_nm_s: 0.05850405395030976
  model.motor_damping_nm_s: 0
  drive.encoder_noise_counts: 1.2257311362876109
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
  drive.peak_current_a: {value: 54.50779905576899, sigma: 2.966440449792839, start: 60, lo: 30, hi: 60, prior: {value: 60, sigma: 3, pull: -1.831}}
  drive.kt_nm_per_a: {value: 0.07414598967609985, sigma: 0.0011490801273059308, start: 0.08, lo: 0.06, hi: 0.09, prior: {value: 0.08, sigma: 0.004, pull: -1.464}}
  model.guide_friction_n: {value: 0.6929866910784038, sigma: 0.19978962139600212, start: 0.66, lo: 0, hi: 20, prior: {value: 0.66, sigma: 0.2, pull: 0.165}}
  model.motor_friction_nm: {value: 0.012720372899813811, sigma: 0.9836145414075209, start: 0, lo: 0, hi: 1}
  model.knee_friction_nm: {value: 0.05321293845772744, sigma: 0.9827525724256689, start: 0, lo: 0, hi: 1}
  model.knee_damping_nm_s: {value: 0.05850405395030976, sigma: 0.05233374756332244, start: 0.05, lo: 0, hi: 0.5}
  model.motor_damping_nm_s: {value: 0, sigma: 0.009995262624018886, start: 0, lo: 0, hi: 0.2, prior: {value: 0, sigma: 0.01, pull: 0}}
  drive.encoder_noise_counts: {value: 1.2257311362876109, sigma: .inf, start: 1, lo: 0.1, hi: 60}
correlations:
  - [1, -0.005, -0.001, 0.084, -0.021, 0.25, 0, -0.036]
  - [-0.005, 1, 0, 0.008, 0.024, 0.028, 0, -0.018]
  - [-0.001, 0, 1, 0.013, -0.025, -0.037, 0.001, 0.003]
  - [0.084, 0.008, 0.013, 1, -0.993, 0.783, -0.042, -0.143]
  - [-0.021, 0.024, -0.025, -0.993, 1, -0.716, 0.062, 0.136]
  - [0.25, 0.028, -0.037, 0.783, -0.716, 1, -0.165, -0.134]
  - [0, 0, 0.001, -0.042, 0.062, -0.165, 1, -0.025]
  - [-0.036, -0.018, 0.003, -0.143, 0.136, -0.134, -0.025, 1]
targets:
  - {scenario: jump, series: data/table_e1.csv, chi2_start: 116.1290567581807, chi2_best: 10.926512250188356, offset_s: -0.011799999999999984, rms_body_z: 0.011018425099294342}
  - {scenario: force, chi2_start: 23.048155859279785, chi2_best: 0.005789242058134843, force_gradient_n_per_m: 185.3117387932144}
  - {scenario: circle, chi2_start: 0.04808554971480847, chi2_best: 4.667494685356365e-06, max_tracking_error_m: 0.010010802192700277}
warnings:
  - "the data do not determine a combination of drive.encoder_noise_counts"
  - "model.motor_friction_nm: barely constrained (sigma 0.9836145414075209 over a range of 1)"
  - "model.knee_friction_nm: barely constrained (sigma 0.9827525724256689 over a range of 1)"
  - "drive.encoder_noise_counts: the data do not constrain it"
  - "model.motor_friction_nm and model.knee_friction_nm: correlation -0.993, the data can hardly tell them apart"
