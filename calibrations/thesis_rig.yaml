# baleka fit thesis_rig.fit.yaml
# Apply it with model.calibration: <this file> (or copy it to calibrations/NAME.yaml and give NAME).
name: thesis_rig
fit_file: thesis_rig.fit.yaml
objective: {start: 777.7547018533694, best: 187.3564880007964, per_dof: 20.817387555644043}  # sum of squared residuals over sigma, priors included
residuals: 17
values:
  drive.peak_current_a: 60
  drive.kt_nm_per_a: 0.07489707609907244
  model.guide_friction_n: 0.7434659725986423
  model.motor_friction_nm: 0
  model.knee_friction_nm: 0.161191550593269
  model.knee_damping_nm_s: 0.07163394706254844
  model.motor_damping_nm_s: 0.0023920020461082416
  drive.encoder_noise_counts: 0.4981635285656523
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
  drive.peak_current_a: {value: 60, sigma: 3.0000000000000004, start: 60, lo: 30, hi: 60, prior: {value: 60, sigma: 3, pull: 0}}
  drive.kt_nm_per_a: {value: 0.07489707609907244, sigma: 0.0011487600667178936, start: 0.08, lo: 0.06, hi: 0.09, prior: {value: 0.08, sigma: 0.004, pull: -1.276}}
  model.guide_friction_n: {value: 0.7434659725986423, sigma: 0.19961598297571484, start: 0.66, lo: 0, hi: 20, prior: {value: 0.66, sigma: 0.2, pull: 0.417}}
  model.motor_friction_nm: {value: 0, sigma: 0.7266763462290049, start: 0, lo: 0, hi: 1}
  model.knee_friction_nm: {value: 0.161191550593269, sigma: 0.8947376997143518, start: 0, lo: 0, hi: 1}
  model.knee_damping_nm_s: {value: 0.07163394706254844, sigma: 0.05683133341619419, start: 0, lo: 0, hi: 0.5}
  model.motor_damping_nm_s: {value: 0.0023920020461082416, sigma: 0.009960275405821513, start: 0, lo: 0, hi: 0.2, prior: {value: 0, sigma: 0.01, pull: 0.239}}
  drive.encoder_noise_counts: {value: 0.4981635285656523, sigma: 0.809690933829581, start: 1, lo: 0.1, hi: 60}
correlations:
  - [1, 0, 0, 0, 0, 0, 0, 0]
  - [0, 1, 0.001, -0.034, 0.092, -0.005, 0.003, -0.005]
  - [0, 0.001, 1, 0.032, -0.004, -0.072, -0.004, 0.009]
  - [0, -0.034, 0.032, 1, -0.696, -0.25, 0.06, 0.598]
  - [0, 0.092, -0.004, -0.696, 1, -0.509, -0.124, -0.862]
  - [0, -0.005, -0.072, -0.25, -0.509, 1, -0.041, 0.424]
  - [0, 0.003, -0.004, 0.06, -0.124, -0.041, 1, 0.272]
  - [0, -0.005, 0.009, 0.598, -0.862, 0.424, 0.272, 1]
targets:
  - {scenario: jump, series: data/table_e1.csv, chi2_start: 579.2395009393855, chi2_best: 10.616687629853235, offset_s: -0.014999999999999979, rms_body_z: 0.010861086312485422}
  - {scenario: force, chi2_start: 23.04815585927778, chi2_best: 0.30210194757832765, force_gradient_n_per_m: 187.1889140451233}
  - {scenario: circle, chi2_start: 175.467045054706, chi2_best: 174.57882794976695, rho_x: 0.9995937990591881, rho_y: 0.9975120428355376, max_tracking_error_m: 0.012565931635371683}
warnings:
  - "model.motor_friction_nm: barely constrained (sigma 0.7266763462290049 over a range of 1)"
  - "model.knee_friction_nm: barely constrained (sigma 0.8947376997143518 over a range of 1)"
