name: bad_range
duration_s: 0.1
model:
  body_mass_kg: -1.0
