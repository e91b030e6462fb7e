# The graph `make demo` runs: a simulated 16×16 piezo-resistive array at 1 kHz, pressed
# by a moving sphere, its frames consumed on another thread. About 10 s, then exit 0.
name: demo
clock: realtime
groups:
  sensors: {wait: spin_then_park}
  sinks: {wait: park}
stages:
  left_array:
    kind: TactileSim
    group: sensors
    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1000, seed: 1}
  left_sink:
    kind: FrameSink
    group: sinks
    params: {print_every: 0}
connections:
  - {from: left_array.frames, to: left_sink.frames, capacity: 64, overflow: drop_oldest}
