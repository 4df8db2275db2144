name: velocity_gain
description: >
  The velocity the firmware reads against the drives' velocity gain: the calibrated jump's
  most negative measured radial velocity, whose thesis reading (sec. 9.5, -3 m/s) is the
  calibration's prior on drive.velocity_gain (calibrations/thesis_rig.fit.yaml).
base: ../jump_table91.yaml
set: {model.calibration: thesis_rig, duration_s: 1.4}
axes:
  - {key: drive.velocity_gain, range: {from: 1.0, to: 2.0, steps: 41}}
metrics: [min_measured_r_dot_m_per_s]
