# The thesis rig's calibration: `baleka fit calibrations/thesis_rig.fit.yaml` writes the
# fit.yaml committed as calibrations/thesis_rig.yaml (scenarios apply it with
# model.calibration: thesis_rig). Fitted on what the thesis measured on the rig: table E.1's
# jump up to touchdown (its first nine points), the load cell's force gradient, table 9.2's
# tracking at Ki 200, and priors for what it measured directly. Held out (never seen here):
# E.1's landing points, the landing's minimum r, the consecutive hops, tracking at Ki 5, 500
# and 800, the drop grid; `baleka fidelity` compares them.
name: thesis_rig
description: the thesis's rig (UCT, 2016) from its video, load cell and tracking records
set: {physics.preset: accurate}
scenarios:
  - {name: jump, file: ../scenarios/jump_table91.yaml, set: {duration_s: 1.4}}
  - {name: force, file: ../scenarios/force_calibration.yaml}
  # One turn after a second's hold (the rho_thesis window is not read: 11 s, not 18).
  - {name: circle, file: ../scenarios/circle_ki200.yaml, set: {trajectory.start_s: 1.0, duration_s: 11.0}}
parameters:
  # The drives' peak limit: the thesis saw the launch saturate at 60 A.
  - {key: drive.peak_current_a, lo: 30, hi: 60, start: 60}
  # Kt: calibrated to 0.08 N m/A (an earlier study found 0.072).
  - {key: drive.kt_nm_per_a, lo: 0.06, hi: 0.09, start: 0.08}
  # The guide: free fall at 9.51 m/s^2 on 2.2 kg is 0.66 N.
  - {key: model.guide_friction_n, lo: 0, hi: 20, start: 0.66}
  # Losses the thesis did not measure.
  - {key: model.motor_friction_nm, lo: 0, hi: 1, start: 0}
  - {key: model.knee_friction_nm, lo: 0, hi: 1, start: 0}
  - {key: model.knee_damping_nm_s, lo: 0, hi: 0.5, start: 0.05}
  # The motors' viscous loss: found negligible.
  - {key: model.motor_damping_nm_s, lo: 0, hi: 0.2, start: 0}
  # The drives' velocity over the true one (the firmware decodes DS1 with KI KS = 20 kHz): its
  # prior below.
  - {key: drive.velocity_gain, lo: 0.5, hi: 3, start: 1}
  # The reach, the knees' extended stop: the circle's far side asks for the straight leg's
  # 0.45 m, which a five-bar cannot reach, and the thesis gives no stop. Only the circle
  # reaches it.
  - {key: model.reach_m, lo: 0.43, hi: 0.4499, start: 0.44, scenarios: [circle]}
  # Encoder noise: only the tracking records can see it.
  - {key: drive.encoder_noise_counts, lo: 0.1, hi: 60, start: 1, log: true, scenarios: [circle]}
priors:
  - {key: drive.peak_current_a, value: 60, sigma: 3}
  - {key: drive.kt_nm_per_a, value: 0.08, sigma: 0.004}
  - {key: model.guide_friction_n, value: 0.66, sigma: 0.2}
  - {key: model.motor_damping_nm_s, value: 0, sigma: 0.01}
  # Sec. 9.5: "during jump testing the leg reached a maximum radial velocity of exactly -3 m/s",
  # as the drives reported it; the model's jump reads -2.0 m/s at a gain of 1.
  # `baleka sweep scenarios/sweeps/velocity_gain.yaml`: the reading against the gain is a line
  # of about -2.2 m/s per unit, scattered by up to 0.2 m/s (where the 5 ms samples fall on
  # the peak), through -3 m/s at 1.42. Its sigma: the reading's 10 % (which jump it was is not
  # said: the video's falls from 0.29 m, the text's 0.4 m would land 1.2 times faster) and
  # the scatter, over the slope.
  - {key: drive.velocity_gain, value: 1.42, sigma: 0.17}
targets:
  # Heights come in 6.25 mm steps and the flight points fit free fall to 7-9 mm: 1 cm.
  - scenario: jump
    series: data/table_e1.csv
    columns: {body_z: 0.01}
    until_s: 0.55
    relative: true
    # Data time 0 is the last frame before the launch: within a frame (42 ms) of its entry.
    align: {event: launch, fit_offset_s: [-0.042, 0.042]}
  - scenario: force
    metrics:
      - {name: force_gradient_n_per_m, value: 185.54, sigma: 3}
  # The deviation the thesis saw on its best circles (0.01 m), a measured fact that bounds how
  # much noise and stick-slip the rig could have had. Table 9.2's rho is not a target: the
  # thesis computed it over a log longer than the turn (rho_thesis_*, docs/fidelity.md), a
  # number time-aligned tracking cannot reach (it made 175 of the fit's chi-squared of 187).
  - scenario: circle
    metrics:
      - {name: max_tracking_error_m, value: 0.01, sigma: 0.005}
optimizer: {method: sbplx, max_evaluations: 300, global_samples: 16, starts: 1, seed: 1}
