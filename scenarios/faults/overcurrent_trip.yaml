name: fault_overcurrent_trip
description: >
  The table 9.1 jump on drives whose cut-out trips when the demand stays above 50 A for 5 ms:
  the saturated 58 A launch trips both drives, which latch the fault and inhibit their bridges
  (until reset and re-enable, which the firmware never sends); the leg goes limp.
duration_s: 2.0
initial: {r_m: 0.217, foot_clearance_m: 0.0}
controller: {law: firmware, table: thesis_jump}
drive: {cutout: true, cutout_current_a: 50, cutout_trip_time_s: 0.005}
events:
  - {t_s: 0.0, type: set, key: controller.phases.*.tangential.scale, value: 0.1}
  - {t_s: 0.6, type: trigger}
expect:
  max_current_a: {min: 0, max: 60}  # no current beyond the drive's peak, ever
  drive_faults: {min: 2, max: 2}  # seeded: the exact count
perturbations:
  - name: no cut-out
    set: {drive.cutout: false}
