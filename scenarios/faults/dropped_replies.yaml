name: fault_dropped_replies
description: >
  The table 9.1 jump with 2 % of all frames on the drive links lost (a receiver that misses a
  frame entirely): a lost request gets no reply, a lost reply leaves its value stale, and the
  cycle is skipped.
duration_s: 3.0
seed: 7
initial: {r_m: 0.217, foot_clearance_m: 0.0}
controller: {law: firmware, table: thesis_jump}
bus: {frame_drop_rate: 0.02}
events:
  - {t_s: 0.0, type: set, key: controller.phases.*.tangential.scale, value: 0.1}
  - {t_s: 0.6, type: trigger}
expect:
  max_current_a: {min: 0, max: 60}  # no current beyond the drive's peak, ever
  missing_replies: {min: 172, max: 172}  # seeded: the exact count
  skipped_cycles: {min: 152, max: 152}  # seeded: the exact count
perturbations:
  - name: no lost frames
    set: {bus.frame_drop_rate: 0}
