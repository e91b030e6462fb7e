# The tactile path at sensor rate: a simulated 16×16, 5 mm piezo-resistive array at
# 1.9 kHz (default non-idealities: gain and offset spread, saturation, 3 % crosstalk,
# noise, drift, a dead taxel), pressed by a sphere that sticks, then slips at 20 mm/s
# from 0.5 s for 1 s. Calibrated from parameters alone (gain = 1 / (counts_per_n ·
# pitch²) = 10 Pa per count, crosstalk matching the sim's coupling_ratio), then contacts,
# tracking and slip, ending in a ContactSink.
#
# TactileSim presses from t = 0, so the tare is kept short (10 frames, 5 ms) and the
# force ramp slow (0.2 s): the tare then sees under 1 % of the load.
name: tactile_16x16
clock: realtime
groups:
  sensor: {wait: spin_then_park}
  tactile: {wait: park}
stages:
  left_array:
    kind: TactileSim
    group: sensor
    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1900, seed: 1,
             indenter: sphere, peak_force_n: 1.2, motion: stick_slip, ramp_s: 0.2,
             onset_s: 0.5, speed_m_s: 0.02, distance_m: 0.02, coupling_ratio: 0.03}
  left_calib:
    kind: TaxelCalibration
    group: tactile
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5,
             crosstalk_ratio: 0.03}
  left_contacts:
    kind: ContactFeatures
    group: tactile
    params: {threshold_pa: 150, noise_frames: 100, noise_k: 6, hysteresis_ratio: 0.5,
             connectivity: 8}
  left_slip:
    kind: ShearSlip
    group: tactile
    params: {velocity_frames: 16, slip_dr_m: 4.0e-6, touch_force_n: 0.5,
             over_force_n: 1.8}
  left_sink:
    kind: ContactSink
    group: tactile
    params: {print_every: 0}
connections:
  - {from: left_array.frames, to: left_calib.raw, capacity: 64, overflow: drop_oldest}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: left_slip.features, capacity: 64, overflow: block}
  - {from: left_slip.contacts, to: left_sink.contacts, capacity: 64, overflow: block}
  - {from: left_slip.events, to: left_sink.events, capacity: 64, overflow: block}
