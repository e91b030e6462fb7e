# The graph `make demo` runs: a simulated 16×16 piezo-resistive array at 1 kHz, pressed
# every 2 s by a sphere circling the array's centre (25 mm/s, so it slips), calibrated,
# its contacts found and tracked — force, centroid, slip and over-force — on another
# thread. The sink prints one contact summary a second and every slip and OVER event;
# the live table shows each stage's rate. About 10 s, then exit 0. Light enough for two
# cores: the tactile group parks between frames.
name: demo
clock: realtime
groups:
  sensors: {wait: spin_then_park}
  tactile: {wait: park}
stages:
  left_array:
    kind: TactileSim
    group: sensors
    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1000, seed: 1}
  left_calib:
    kind: TaxelCalibration
    group: tactile
    params: {gain_pa_per_count: 10, tare_frames: 10, crosstalk_ratio: 0.03}
  left_contacts:
    kind: ContactFeatures
    group: tactile
    params: {threshold_pa: 150}
  left_slip:
    kind: ShearSlip
    group: tactile
    params: {touch_force_n: 0.5, over_force_n: 1.8}
  left_sink:
    kind: ContactSink
    group: tactile
    params: {print_every: 1000}
connections:
  - {from: left_array.frames, to: left_calib.raw, capacity: 64, overflow: drop_oldest}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: left_slip.features, capacity: 64, overflow: block}
  - {from: left_slip.contacts, to: left_sink.contacts, capacity: 64, overflow: block}
  - {from: left_slip.events, to: left_sink.events, capacity: 64, overflow: block}
