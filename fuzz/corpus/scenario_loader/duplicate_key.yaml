name: dup
duration_s: 1
duration_s: 2
