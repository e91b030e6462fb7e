format: vtpipe-taxel-calibration
version: 1
sensor_id: 3
rows: 2
cols: 2
gain_pa_per_count: [10, 10, 10, 10]
offset_counts: [100, 101, 99, 100]
pwl:
  - {0: 0, 100: 1000}
  - {0: 0, 100: 1000}
  - {0: 0, 50: 400, 100: 1000}
  - {-10: -100, 100: 1000}
crosstalk:
  symmetric: false
  triplets:
    - [0, 1, 0.03]
    - [1, 0, 0.02]
    - [2, 3, 0.03]
