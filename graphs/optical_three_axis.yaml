# The optical three-axis tactile sensor (docs/design.md#the-science): a simulated camera views 41 rubber
# sensing elements under a scripted press, shear ramp and slip (2 s per cycle, 100 Hz);
# OpticalThreeAxis turns each image into per-element three-axis forces and the
# SEARCH/MOVE/TOUCH/SLIP/OVER flags. Sensor parameters (layout, C_v, material function,
# shear stiffness) are the defaults on both stages, so the estimate matches the sim's
# truth; if you change one, set the same value on the other.
#   build/apps/vtpipe/vtpipe run graphs/optical_three_axis.yaml --duration 4
name: optical_three_axis
clock: realtime
groups:
  camera: {wait: park}
  tactile: {wait: park}
stages:
  dome_camera:
    kind: OpticalSim
    group: camera
    params: {rate_hz: 100, seed: 1, noise_grey: 1.0, blur_px: 0.8, peak_force_n: 1.5,
             peak_shear_n: 0.3, shear_direction_rad: 0.5, slip_speed_m_s: 0.001}
  three_axis:
    kind: OpticalThreeAxis
    group: tactile
    params: {roi_radius_px: 13, baseline_frames: 10, touch_force_n: 0.5, over_force_n: 1.8,
             dr_m: 4.0e-6, soft_delta_n: 0.08, progress_time_s: 0.1}
  forces_sink:
    kind: OpticalForcesSink
    group: tactile
    params: {print_every: 20}
connections:
  - {from: dome_camera.images, to: three_axis.images, capacity: 4, overflow: drop_oldest}
  - {from: three_axis.forces, to: forces_sink.forces, capacity: 16, overflow: block}
