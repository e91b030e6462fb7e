# Tactile reorientation on a planar face (the grasping paper's "reorient until |φ| < 1°",
# here for a flat pad on a tapered prism): the left pad (flat, 16×16 × 5 mm) approaches
# the +y face of a 40 mm square prism whose faces lean 0.05 rad (2.9°) toward its axis.
# Touching, the vertical pad presses a wedge at the wider base. TactileServo keeps 1 N
# with the pressure centroid at the array's centre, P_tact = (vz, ωx, ωy) pivoting at the
# contact: the rolling rows turn the pad until the pressure is even, i.e. the pad lies on
# the face. TwistFusion brings the sensor twist into W for the plant.
name: prism_align
clock: simulated
groups:
  loop: {wait: park}
stages:
  plant:
    kind: PlantSim
    group: loop
    params: {control_rate_hz: 250, object: prism, object_radius_m: 0.02, object_height_m: 0.1,
             prism_taper_rad: 0.05, fingertip: flat, opening_m: 0.1, max_opening_m: 0.12,
             tool_y_m: -0.027, tool_z_m: 0.05, friction_coefficient: 0.3, seed: 51}
  left_calib:
    kind: TaxelCalibration
    group: loop
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5, crosstalk_ratio: 0.03}
  left_contacts:
    kind: ContactFeatures
    group: loop
    params: {threshold_pa: 150, noise_frames: 10, noise_k: 6}
  tservo:
    kind: TactileServo
    group: loop
    params: {set_x_m: 0.0375, set_y_m: 0.0375, set_force_n: 1.0, set_orientation_rad: 1.5708,
             kp: [1, 0.5, 0.005, 1], ki: [0, 0, 0, 0], approach_speed_m_s: 0.005,
             jacobian_scale: [1, 1, 1, 50, 50, 1], projector_diagonal: [0, 0, 1, 1, 1, 0],
             pivot_at_contact: true, sensor_frame: sensor_left, base_frame: world}
  fusion:
    kind: TwistFusion
    group: loop
    params: {sensor_frame: sensor_left, priority: none, p_tact_diagonal: [0, 0, 1, 1, 1, 0],
             p_vis_diagonal: [0, 0, 0, 0, 0, 0], visual_timeout_s: 0.1}
record:                    # for `vtpipe plot runs/prism_align.vtlog --out runs/prism_align`
  path: runs/prism_align.vtlog
  streams: [plant.truth, left_contacts.contacts, tservo.status, fusion.twist]
connections:
  - {from: plant.tactile_left, to: left_calib.raw, capacity: 64, overflow: block}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: tservo.contacts, capacity: 64, overflow: block}
  - {from: tservo.twist, to: fusion.tactile, capacity: 64, overflow: block}
  - {from: plant.sensor_pose_left, to: fusion.pose, capacity: 8, overflow: drop_oldest}
  - {from: fusion.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}
