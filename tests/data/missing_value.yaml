name: bad_missing
duration_s: 0.1
events:
  - {type: trigger}
