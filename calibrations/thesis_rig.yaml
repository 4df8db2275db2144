# baleka fit thesis_rig.fit.yaml
# Apply it with model.calibration: <this file> (or copy it to calibrations/NAME.yaml and give NAME).
name: thesis_rig
fit_file: thesis_rig.fit.yaml
objective: {start: 139.22529816717534, best: 15.167153544432457, per_dof: 2.5278589240720764}  # sum of squared residuals over sigma, priors included
residuals: 15
values:
  drive.peak_current_a: 55.56936907440942
  drive.kt_nm_per_a: 0.07447148222183969
  model.guide_friction_n: 0.7571901185473157
  model.motor_friction_nm: 0.004689048547450144
  model.knee_friction_nm: 0.11587228186482422
  model.knee_damping_nm_s: 0.0652430412211165
  model.motor_damping_nm_s: 0
  model.reach_m: 0.4404717654083785
  drive.encoder_noise_counts: 0.32784591575604816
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
  drive.peak_current_a: {value: 55.56936907440942, sigma: 2.9783026664719285, start: 60, lo: 30, hi: 60, prior: {value: 60, sigma: 3, pull: -1.477}}
  drive.kt_nm_per_a: {value: 0.07447148222183969, sigma: 0.0011491441326578803, start: 0.08, lo: 0.06, hi: 0.09, prior: {value: 0.08, sigma: 0.004, pull: -1.382}}
  model.guide_friction_n: {value: 0.7571901185473157, sigma: 0.19982076123714299, start: 0.66, lo: 0, hi: 20, prior: {value: 0.66, sigma: 0.2, pull: 0.486}}
  model.motor_friction_nm: {value: 0.004689048547450144, sigma: 0.7787256086346298, start: 0, lo: 0, hi: 1}
  model.knee_friction_nm: {value: 0.11587228186482422, sigma: 1.0240164762983346, start: 0, lo: 0, hi: 1}
  model.knee_damping_nm_s: {value: 0.0652430412211165, sigma: 0.026801779334246975, start: 0.05, lo: 0, hi: 0.5}
  model.motor_damping_nm_s: {value: 0, sigma: 0.00998558618573711, start: 0, lo: 0, hi: 0.2, prior: {value: 0, sigma: 0.01, pull: 0}}
  model.reach_m: {value: 0.4404717654083785, sigma: .inf, start: 0.44, lo: 0.43, hi: 0.4499}
  drive.encoder_noise_counts: {value: 0.32784591575604816, sigma: .inf, start: 1, lo: 0.1, hi: 60}
correlations:
  - [1, -0.004, -0.002, 0.026, 0.033, 0.41, 0.006, -0.075, 0.075]
  - [-0.004, 1, -0.001, 0.009, 0.021, 0.063, 0.002, -0.03, 0.03]
  - [-0.002, -0.001, 1, -0.037, 0.027, -0.104, 0.001, -0.019, 0.019]
  - [0.026, 0.009, -0.037, 1, -0.993, 0.562, 0.045, 0.97, -0.97]
  - [0.033, 0.021, 0.027, -0.993, 1, -0.473, -0.025, -0.987, 0.987]
  - [0.41, 0.063, -0.104, 0.562, -0.473, 1, -0.199, 0.397, -0.397]
  - [0.006, 0.002, 0.001, 0.045, -0.025, -0.199, 1, 0.023, -0.023]
  - [-0.075, -0.03, -0.019, 0.97, -0.987, 0.397, 0.023, 1, -1]
  - [0.075, 0.03, 0.019, -0.97, 0.987, -0.397, -0.023, -1, 1]
targets:
  - {scenario: jump, series: data/table_e1.csv, chi2_start: 116.1290567581807, chi2_best: 10.797905514977295, offset_s: -0.013549999999999987, rms_body_z: 0.010953388879437824}
  - {scenario: force, chi2_start: 23.048155859279785, chi2_best: 0.03805566044732032, force_gradient_n_per_m: 186.12523580207116}
  - {scenario: circle, chi2_start: 0.0480855497148669, chi2_best: 0.0035969890955234586, max_tracking_error_m: 0.010299874519404511}
warnings:
  - "the data do not determine a combination of model.reach_m, drive.encoder_noise_counts"
  - "model.motor_friction_nm: barely constrained (sigma 0.7787256086346298 over a range of 1)"
  - "model.knee_friction_nm: barely constrained (sigma 1.0240164762983346 over a range of 1)"
  - "model.reach_m: the data do not constrain it"
  - "drive.encoder_noise_counts: the data do not constrain it"
  - "model.motor_friction_nm and model.knee_friction_nm: correlation -0.993, the data can hardly tell them apart"
  - "model.motor_friction_nm and model.reach_m: correlation 0.97, the data can hardly tell them apart"
  - "model.motor_friction_nm and drive.encoder_noise_counts: correlation -0.97, the data can hardly tell them apart"
  - "model.knee_friction_nm and model.reach_m: correlation -0.987, the data can hardly tell them apart"
  - "model.knee_friction_nm and drive.encoder_noise_counts: correlation 0.987, the data can hardly tell them apart"
  - "model.reach_m and drive.encoder_noise_counts: correlation -1, the data can hardly tell them apart"
