name: sil_pc_session
description: >
  The rig's own firmware in the loop: the leg on the bench (body held on its guide, foot clear
  of the floor, hip at 0.6 m) with the firmware tree the lab flashed, built for the host and
  driving baleka's drives over the emulated RS-485 links. As the lab's GUI did, the PC enables
  the drives (op 1 WRITE_ENABLE, op 2 BRIDGE_ENABLE) once the firmware's PC receive is armed
  (after its one-second HAL_Delay) and starts control (op 30) with a spring at r = 0.25 m.
  Give the tree: --set firmware.source=DIR (or write it here, relative to this file).
duration_s: 3
initial: {r_m: 0.30, hip_height_m: 0.6, body_locked: true}
firmware: {backend: sil}
metrics: {hops: false}
events:
  # The packets as the lab's GUI sent them (built with baleka.pclink.encode_command): every
  # packet carries the gains, and the firmware reloads them from each. ks_r 800 N/m, kd_r
  # 20 N s/m, ks_s 300 N/m, kd_s 10 N s/m, k_r = k_s = 1, r_cmd 0.25 m.
  - {t_s: 1.10, type: pc, key: 7E5B01000000000000000000000000000000000000803E000000000000803F0000803F0000000000000000000048440000A04100009643000020410AD7A33D000055A55D7E}  # op 1 WRITE_ENABLE
  - {t_s: 1.20, type: pc, key: 7E5B02000000000000000000000000000000000000803E000000000000803F0000803F0000000000000000000048440000A04100009643000020410AD7A33D000061A15D7E}  # op 2 BRIDGE_ENABLE
  - {t_s: 1.30, type: pc, key: 7E5B1E000000000000000000000000000000000000803E000000000000803F0000803F0000000000000000000048440000A04100009643000020410AD7A33D040052945D7E}  # op 30, START
