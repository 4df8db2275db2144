name: bad_nesting
duration_s: 0.1
physics:
  timestep_s: 0.00012
