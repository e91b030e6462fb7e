# The graph the installed subscriber example is tested against (install_test.sh): the
# demo's simulated tactile chain, its contact sets published on DDS at 100 Hz (every
# 10th of 1 kHz). The test sets the topic with --set and the domain with $VTP_DDS_DOMAIN.
name: publish_contacts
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
  contacts_out:
    kind: DdsPublish
    group: tactile
    params: {topic: vtp/left/contacts, type: ContactSet, qos: sensor, depth: 8, decimation: 10}
connections:
  - {from: left_array.frames, to: left_calib.raw, capacity: 64, overflow: drop_oldest}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: contacts_out.in, capacity: 64, overflow: block}
