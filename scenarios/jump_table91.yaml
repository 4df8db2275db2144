name: jump_table91
description: >
  Jump test (thesis 9.5): table 9.1's phases - stance (632.8 N/m, r 0.25), decompression
  launch (1726.6 N/m, r 0.40), flight from r >= 0.38 (632.8 N/m, r 0.30), compliant landing -
  on the final firmware's law (the robot's; its k_s = 0.1 makes the arc spring of 400 act as
  40). Trigger at 0.6 s after the crouch settles. Drives at AMC's defaults (60 A peak, 30 A
  continuous, 2 s / 10 s foldback, no cut-out); the 58 A firmware clamp saturates the launch.
duration_s: 3.0
initial: {r_m: 0.217, foot_clearance_m: 0.0}
controller: {law: firmware, table: thesis_jump}
events:
  - {t_s: 0.0, type: set, key: all.tangential.scale, value: 0.1}
  - {t_s: 0.6, type: trigger}
