format: vtpipe-taxel-calibration
version: 1
sensor_id: 7
rows: 2
cols: 3
gain_pa_per_count:
  - [1, 2, 3]
  - [4, 5, 6]
offset_counts: 100
pwl: {0: 0, 10: 100, 20: 150}
dead: [[1, 2], [0, 0]]
crosstalk: {ratio: 0.05}
