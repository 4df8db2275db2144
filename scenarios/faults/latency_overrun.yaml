name: fault_latency_overrun
description: >
  The table 9.1 jump with drives that answer 700 us after a request, longer than the 0.6 ms
  the firmware leaves after its last read: the velocity reply misses the parse, the current
  write arrives while the drive is still answering and is dropped, every cycle is skipped,
  and the drives hold their last current - the robot cannot jump.
duration_s: 2.0
initial: {r_m: 0.217, foot_clearance_m: 0.0}
controller: {law: firmware, table: thesis_jump}
bus: {latency_us: 700, check_timing: false}
events:
  - {t_s: 0.0, type: set, key: controller.phases.*.tangential.scale, value: 0.1}
  - {t_s: 0.6, type: trigger}
expect:
  max_current_a: {min: 0, max: 60}  # no current beyond the drive's peak, ever
  missing_replies: {min: 800, max: 800}  # seeded: the exact count
  skipped_cycles: {min: 400, max: 400}  # seeded: the exact count
  dropped_requests: {min: 2, max: 2}  # seeded: the exact count
  degraded: {min: 1, max: 1}  # every cycle skipped: the run is known to be degraded
perturbations:
  - name: latency 150 us
    set: {bus.latency_us: 150}
