name: fault_ber_1e-3
description: >
  The table 9.1 jump (firmware law) with a bit-error rate of 1e-3 per bit on every drive link,
  both directions (motor noise on the RS-485 lines). Corrupted replies fail the firmware's
  data CRC or lose their start bytes: the value stays stale, and a cycle without all six
  values fresh is skipped (the drives keep their last current).
duration_s: 3.0
seed: 7
initial: {r_m: 0.217, foot_clearance_m: 0.0}
controller: {law: firmware, table: thesis_jump}
bus: {bit_error_rate: 1e-3}
events:
  - {t_s: 0.0, type: set, key: controller.phases.*.tangential.scale, value: 0.1}
  - {t_s: 0.6, type: trigger}
expect:
  max_current_a: {min: 0, max: 60}  # no current beyond the drive's peak, ever
  crc_errors: {min: 135, max: 135}  # seeded: the exact count
  missing_replies: {min: 433, max: 433}  # seeded: the exact count
  skipped_cycles: {min: 332, max: 332}  # seeded: the exact count
  degraded: {min: 1, max: 1}  # the bridge never came on: the run is known to be degraded
perturbations:
  - name: no bit errors
    set: {bus.bit_error_rate: 0}
