# Tactile exploration on the closed-loop plant: the left pad (flat, 16×16 × 5 mm) palpates
# a 20 mm-radius cylinder standing on the mount in an S-shaped sweep, and PointCloud
# registers each contact into the object frame and fits a cylinder.
#   - TactileServo keeps the contact at the array's centre with 1 N (P_tact: vz, ωx, ωy):
#     its rolling rows turn the pad round the cylinder, pivoting about the contact;
#   - VisualServo (explore) slides the contact along the S path p_c^o(t): ξ along the
#     tangent x_O (2 mm/s, ±16 mm back and forth), η = 10 mm · sin along the axis z_O
#     (pitch 16 mm) with P_vis = vx, vy in S;
#   - TwistFusion adds them (priority none) and PlantSim moves the tool.
# The object pose comes from a simulated camera 0.5 m above the mount (PlantCamera, 31 Hz,
# 640×480, f 600 px, noise σ 2) reading a 30 mm AprilTag 36h11 on the cylinder's top cap
# with MarkerPose (the default path: libapriltag to acquire, edge-refined corners,
# tracking). The pad is stiff (5000 N/m): the registered points lie F/k = 0.2 mm inside
# the surface.
name: seed_exploration
clock: simulated
groups:
  loop: {wait: park}
  vision: {wait: park}     # camera rendering and marker detection off the control thread
stages:
  plant:
    kind: PlantSim
    group: loop
    params: {control_rate_hz: 250, object: cylinder, object_radius_m: 0.02, object_height_m: 0.1,
             fingertip: flat, opening_m: 0.1, max_opening_m: 0.12, tool_y_m: -0.029,
             tool_z_m: 0.05, friction_coefficient: 0.3, contact_stiffness_n_m: 5000, seed: 31}
  camera:
    kind: PlantCamera
    group: vision
    params: {every: 8, camera_xyz_m: "0.05 0.05 0.55", camera_quat_wxyz: "0 1 0 0",
             noise_sigma: 2, supersample: 4, marker_id: 7, marker_size_m: 0.03,
             marker_z_m: 0.05}
  marker:
    kind: MarkerPose
    group: vision
    params: {dictionary: DICT_APRILTAG_36h11, marker_size_m: 0.03,
             marker_ids: "7", marker_offsets: "0,0,0.05,0,0,0",
             X_WC: "0.05,0.05,0.55,3.141592653589793,0,0", tracking: true}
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
             kp: [1, 1, 0.005, 1], ki: [0, 0, 0, 0], approach_speed_m_s: 0.005,
             jacobian_scale: [1, 1, 1, 50, 50, 1], projector_diagonal: [0, 0, 1, 1, 1, 0],
             pivot_at_contact: true, sensor_frame: sensor_left, base_frame: world}
  vservo:
    kind: VisualServo
    group: loop
    params: {mode: explore, contact_target_o_m: "0 0.02 0", explore_u_o: "1 0 0",
             explore_w_o: "0 0 1", explore_speed_m_s: 0.002, length_m: 0.032,
             amplitude_m: 0.01, pitch_m: 0.016, position_gain_per_s: 2,
             body_frame: sensor_left}
  fusion:
    kind: TwistFusion
    group: loop
    params: {sensor_frame: sensor_left, priority: none, p_tact_diagonal: [0, 0, 1, 1, 1, 0],
             p_vis_diagonal: [1, 1, 0, 0, 0, 0], visual_timeout_s: 0.1}
  cloud:
    kind: PointCloud
    group: loop
    params: {primitive: cylinder, min_spacing_m: 0.0005, publish_every: 250, min_force_n: 0.3}
record:                    # for `vtpipe plot runs/seed_exploration.vtlog --out runs/seed_exploration`
  path: runs/seed_exploration.vtlog
  streams: [marker.poses, plant.truth, left_contacts.contacts, tservo.status, cloud.cloud, fusion.twist]
connections:
  - {from: plant.tactile_left, to: left_calib.raw, capacity: 64, overflow: block}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: tservo.contacts, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: vservo.contacts, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: cloud.contacts, capacity: 64, overflow: block}
  - {from: plant.truth, to: camera.truth, capacity: 64, overflow: drop_oldest}
  - {from: camera.frames, to: marker.frames, capacity: 4, overflow: block}
  - {from: marker.poses, to: vservo.object, capacity: 8, overflow: drop_oldest}
  - {from: plant.sensor_pose_left, to: vservo.sensor_pose, capacity: 8, overflow: drop_oldest}
  - {from: marker.poses, to: cloud.object, capacity: 8, overflow: drop_oldest}
  - {from: plant.sensor_pose_left, to: cloud.sensor_pose, capacity: 8, overflow: drop_oldest}
  - {from: tservo.twist, to: fusion.tactile, capacity: 64, overflow: block}
  - {from: vservo.twist, to: fusion.visual, capacity: 8, overflow: drop_oldest}
  - {from: plant.sensor_pose_left, to: fusion.pose, capacity: 8, overflow: drop_oldest}
  - {from: fusion.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}
