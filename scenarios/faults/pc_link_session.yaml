name: pc_link_session
description: >
  A PC session over the PC link, as `baleka serve` records one: the leg on the bench (body
  held, foot clear of the floor), the final firmware as flashed. Nothing moves for the first
  second (the PC may not talk yet, and has not set the drives up: the leg hangs straight);
  then the PC enables the drives, starts control with a spring at r_cmd 0.30 m, sends a
  packet with a flipped bit (counted, ignored) and moves r_cmd to 0.36 m.
duration_s: 2.0
initial: {r_m: 0.30, hip_height_m: 0.6, body_locked: true}
pc_link: {mode: flashed}
metrics: {hops: false}
events:
  # op 1, WRITE_ENABLE (after the firmware's first second)
  - {t_s: 1.1, type: pc, key: "7E 5B 01 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 9A 99 99 3E 00 00 00 00 00 00 80 3F 00 00 80 3F 00 00 00 00 00 00 00 00 00 00 48 44 00 00 A0 41 00 00 96 43 00 00 20 41 0A D7 A3 3D 00 00 77 B6 5D 7E"}
  # op 2, BRIDGE_ENABLE
  - {t_s: 1.11, type: pc, key: "7E 5B 02 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 9A 99 99 3E 00 00 00 00 00 00 80 3F 00 00 80 3F 00 00 00 00 00 00 00 00 00 00 48 44 00 00 A0 41 00 00 96 43 00 00 20 41 0A D7 A3 3D 00 00 43 B2 5D 7E"}
  # op 30 with START: the spring at r_cmd 0.30 m (k_r 1, ks_r 800, kd_r 20)
  - {t_s: 1.12, type: pc, key: "7E 5B 1E 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 9A 99 99 3E 00 00 00 00 00 00 80 3F 00 00 80 3F 00 00 00 00 00 00 00 00 00 00 48 44 00 00 A0 41 00 00 96 43 00 00 20 41 0A D7 A3 3D 04 00 70 87 5D 7E"}
  # op 0, KILL_BRIDGE, one bit flipped: its CRC fails, control carries on
  - {t_s: 1.4, type: pc, key: "7E 5B 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 9A 99 99 3E 00 00 00 00 00 00 80 3E 00 00 80 3F 00 00 00 00 00 00 00 00 00 00 48 44 00 00 A0 41 00 00 96 43 00 00 20 41 0A D7 A3 3D 00 00 64 4A 5D 7E"}
  # op 30 with START: r_cmd 0.36 m
  - {t_s: 1.5, type: pc, key: "7E 5B 1E 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 EC 51 B8 3E 00 00 00 00 00 00 80 3F 00 00 80 3F 00 00 00 00 00 00 00 00 00 00 48 44 00 00 A0 41 00 00 96 43 00 00 20 41 0A D7 A3 3D 04 00 32 14 5D 7E"}
expect:
  pc_packets: {min: 4, max: 4}  # the four good packets
  pc_rejected: {min: 1, max: 1}  # the flipped bit
  pc_bytes_lost: {min: 0, max: 0}
  pc_unused: {min: 2, max: 2}  # ops 1 and 2: their gains no cycle took (START was clear)
  pc_queue_drops: {min: 0, max: 0}
  pc_telemetry: {min: 399, max: 399}  # every 5 ms from 5 ms
  min_leg_radius_m: {min: 0.28, max: 0.31}  # held near 0.30 m, then 0.36 m
perturbations:
  - name: PC talks during the start-up delay
    set: {pc_link.start_delay_us: 1200000}
