name: listing9_loop
description: >
  The jump logic of thesis listing 9 (final firmware, commented out): on the trigger, crouch
  (r 0.25) for more than 1000 control cycles (5 s), thrust (1726 N/m, r 0.40), catch at
  r >= 0.38 (633 N/m, r 0.30), which re-arms the trigger: a slow hop every 5 s. Firmware law.
duration_s: 12.0
initial: {r_m: 0.25, foot_clearance_m: 0.0}
controller: {law: firmware, table: listing9}
events:
  - {t_s: 0.2, type: trigger}
expect:
  apex_height_m: {value: 0.3929, tol_pct: 5}
  launches: {min: 2, max: 2}
perturbations:
  - name: crouch of 2000 cycles
    set: {controller.transitions.1.when.0.value: 2000}
