name: bad_type
duration_s: 0.1
drive:
  peak_current_a: lots
