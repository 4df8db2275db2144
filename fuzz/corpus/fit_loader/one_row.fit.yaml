name: one_row
scenarios: [{name: base, file: base.yaml}]
parameters: [{key: model.guide_friction_n, lo: 0, hi: 2, start: 0.66}]
targets: [{scenario: base, series: rec.csv, columns: {r: 0.01}, from_s: 0.05, until_s: 0.05}]
