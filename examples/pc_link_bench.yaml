name: pc_link_bench
description: >
  The leg on the bench for the PC link (baleka serve): body held on its guide with the foot
  clear of the floor (hip at 0.6 m), the final firmware as flashed. Nothing moves until a PC
  enables the drives (ops 1 and 2) and starts control with a gain set (op 30).
duration_s: 60
initial: {r_m: 0.30, hip_height_m: 0.6, body_locked: true}
pc_link: {mode: flashed}
metrics: {hops: false}
