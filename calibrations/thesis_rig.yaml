# baleka fit thesis_rig.fit.yaml
# Apply it with model.calibration: <this file> (or copy it to calibrations/NAME.yaml and give NAME).
name: thesis_rig
fit_file: thesis_rig.fit.yaml
objective: {start: 145.32910439554902, best: 16.10482899396109, per_dof: 2.6841381656601815}  # sum of squared residuals over sigma, priors included
residuals: 16
values:
  drive.peak_current_a: 54.58095672848319
  drive.kt_nm_per_a: 0.0741256030372172
  model.guide_friction_n: 0.7035549717391694
  model.motor_friction_nm: 0.022424887603451134
  model.knee_friction_nm: 0.043141747147472084
  model.knee_damping_nm_s: 0.058227348658214884
  model.motor_damping_nm_s: 0.0002141764160393906
  drive.velocity_gain: 1.4402564436950747
  model.reach_m: 0.44001752512614795
  drive.encoder_noise_counts: 0.9558781169767967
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
  drive.peak_current_a: {value: 54.58095672848319, sigma: 2.9632950425965983, start: 60, lo: 30, hi: 60, prior: {value: 60, sigma: 3, pull: -1.806}}
  drive.kt_nm_per_a: {value: 0.0741256030372172, sigma: 0.0011490448214088024, start: 0.08, lo: 0.06, hi: 0.09, prior: {value: 0.08, sigma: 0.004, pull: -1.469}}
  model.guide_friction_n: {value: 0.7035549717391694, sigma: 0.1998178199151414, start: 0.66, lo: 0, hi: 20, prior: {value: 0.66, sigma: 0.2, pull: 0.218}}
  model.motor_friction_nm: {value: 0.022424887603451134, sigma: 1.4025218891771645, start: 0, lo: 0, hi: 1}
  model.knee_friction_nm: {value: 0.043141747147472084, sigma: 1.5262237020619127, start: 0, lo: 0, hi: 1}
  model.knee_damping_nm_s: {value: 0.058227348658214884, sigma: 0.05250979964115523, start: 0.05, lo: 0, hi: 0.5}
  model.motor_damping_nm_s: {value: 0.0002141764160393906, sigma: 0.00999201652427703, start: 0, lo: 0, hi: 0.2, prior: {value: 0, sigma: 0.01, pull: 0.021}}
  drive.velocity_gain: {value: 1.4402564436950747, sigma: 0.1698623958057354, start: 1, lo: 0.5, hi: 3, prior: {value: 1.42, sigma: 0.17, pull: 0.119}}
  model.reach_m: {value: 0.44001752512614795, sigma: 0.008736085372553574, start: 0.44, lo: 0.43, hi: 0.4499}
  drive.encoder_noise_counts: {value: 0.9558781169767967, sigma: .inf, start: 1, lo: 0.1, hi: 60}
correlations:
  - [1, -0.005, -0.002, 0.03, 0.009, 0.165, -0.002, -0.003, 0.025, 0]
  - [-0.005, 1, 0, -0.001, 0.022, 0.021, -0.001, -0.001, -0.004, 0]
  - [-0.002, 0, 1, 0.011, -0.018, -0.035, 0, -0.001, 0.01, 0]
  - [0.03, -0.001, 0.011, 1, -0.995, 0.842, -0.05, 0.009, 0.851, 0]
  - [0.009, 0.022, -0.018, -0.995, 1, -0.798, -0.008, -0.011, -0.847, 0]
  - [0.165, 0.021, -0.035, 0.842, -0.798, 1, -0.089, 0.001, 0.715, 0]
  - [-0.002, -0.001, 0, -0.05, -0.008, -0.089, 1, 0.001, -0.044, 0]
  - [-0.003, -0.001, -0.001, 0.009, -0.011, 0.001, 0.001, 1, 0.005, 0]
  - [0.025, -0.004, 0.01, 0.851, -0.847, 0.715, -0.044, 0.005, 1, 0]
  - [0, 0, 0, 0, 0, 0, 0, 0, 0, 1]
targets:
  - {scenario: jump, series: data/table_e1.csv, chi2_start: 116.1290567581807, chi2_best: 10.614407354612007, offset_s: -0.011549999999999986, rms_body_z: 0.010859919865988376}
  - {scenario: force, chi2_start: 23.048155859279785, chi2_best: 0.008662218853860575, force_gradient_n_per_m: 185.26078687408227}
  - {scenario: circle, chi2_start: 0.0480855497148669, chi2_best: 8.210608073901276e-07, max_tracking_error_m: 0.009995469379713025}
warnings:
  - "model.motor_friction_nm: barely constrained (sigma 1.4 over a range of 1)"
  - "model.knee_friction_nm: barely constrained (sigma 1.53 over a range of 1)"
  - "drive.encoder_noise_counts: the data do not constrain it"
  - "model.motor_friction_nm and model.knee_friction_nm: correlation -0.995, the data can hardly tell them apart"
