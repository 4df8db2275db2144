name: bad_unknown
duration_s: 0.1
initial:
  r_m: 0.3
  radius: 0.3
