name: hops_firmware_bak
description: >
  The firmware's continuous hop (main.c.bak) exactly as written: thrust while triggered, catch
  at r >= 0.35, crouch and re-trigger as soon as r < 0.35 - which in this model also fires in
  the air after the catch, so the hops come short and irregular. Firmware law.
duration_s: 4.0
initial: {r_m: 0.25, foot_clearance_m: 0.0}
controller: {law: firmware, table: continuous_hop}
events:
  - {t_s: 0.5, type: trigger}
expect:
  apex_height_m: {value: 0.20058, tol_pct: 5}
perturbations:
  - name: peak current 30 A
    set: {drive.peak_current_a: 30}
