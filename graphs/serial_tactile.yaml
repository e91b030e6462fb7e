# A real tactile array on a serial line: SerialTactile reads a 16×16 array that prints
# one csv line of raw counts per frame (e.g. an Arduino: `v0,v1,...,v255\r\n`), on its
# own reader thread; TaxelCalibration tares it over its first 50 frames (keep the array
# untouched at start) at 10 Pa per count; ContactFeatures finds the contacts; ContactSink
# prints a summary every 500 sets. Point it at your device and rate with --set:
#
#   vtpipe run graphs/serial_tactile.yaml --set array.device=/dev/ttyACM0 \
#       --set array.baud=921600 --set array.csv_device_time_column=true
#
# (a stable name from /dev/serial/by-id/ survives replugging). An absent or unplugged
# device is retried with back-off (`reconnects` in the stats), so the graph waits for it.
# The binary protocols (dsacon32m, framed) are chosen with `protocol:`.
#
# graphs_run: skip (needs a device; tests/stages/serial/serial_graph_test runs this file
# against a fake one on a pseudo-terminal)
name: serial_tactile
clock: realtime
groups:
  sensor: {wait: spin_then_park}
  tactile: {wait: park}
stages:
  array:
    kind: SerialTactile
    group: sensor
    params: {device: /dev/ttyACM0, baud: 921600, protocol: csv, rows: 16, cols: 16,
             pitch_m: 0.005, sensor_id: 0, reopen_initial_s: 0.1, reopen_max_s: 2}
  calib:
    kind: TaxelCalibration
    group: tactile
    params: {gain_pa_per_count: 10, tare_frames: 50, drift_tau_s: 0}
  contacts:
    kind: ContactFeatures
    group: tactile
    params: {threshold_pa: 150, noise_frames: 100, noise_k: 6, hysteresis_ratio: 0.5,
             connectivity: 8}
  sink:
    kind: ContactSink
    group: tactile
    params: {print_every: 500}
connections:
  - {from: array.frames, to: calib.raw, capacity: 256, overflow: drop_oldest}
  - {from: calib.frames, to: contacts.frames, capacity: 64, overflow: block}
  - {from: contacts.contacts, to: sink.contacts, capacity: 64, overflow: block}
