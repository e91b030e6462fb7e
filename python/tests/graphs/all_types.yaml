# Test graph for python/tests: the closed-loop grasp of graphs/seed_grasp_vision_touch.yaml
# (camera, trackers, image servo, fusion, supervisor) plus an optical sensor, a tactile
# servo and a point cloud, recording one stream of every wire type a stage can produce
# (all of wire/wire_types.cpp but FramePose and PlantCommand, which no stage emits).
# The record path is set by the test (--set record.path=...).
name: python_all_types
clock: simulated
groups:
  loop: {wait: park}
stages:
  plant:
    kind: PlantSim
    group: loop
    params: {control_rate_hz: 250, object: tube, object_radius_m: 0.005, object_height_m: 0.1,
             object_density_kg_m3: 2700, fingertip: cylinder, fingertip_radius_m: 0.02,
             rows: 16, cols: 8, pitch_m: 0.005, friction_coefficient: 0.5,
             contact_stiffness_n_m: 1000, tool_x_m: -0.06, tool_y_m: 0, tool_z_m: 0.17,
             opening_m: 0.04, seed: 21}
  camera:
    kind: PlantCamera
    group: loop
    params:
      every: 8
      camera_xyz_m: "-0.3 0 0.25"
      camera_quat_wxyz: "0.371748 -0.601501 0.601501 -0.371748"
      stereo: true
      stereo_baseline_m: 0.1
      stereo_vergence_rad: 0.2
      noise_sigma: 2
      supersample: 1
      marker_x_m: 1.0
      patch_1_name: tube_end
      patch_1_size_m: 0.02
      patch_1_x_m: 0.004
      patch_1_y_m: -0.01
      patch_1_z_m: 0.05
      patch_1_pitch_rad: -1.107
      patch_2_name: finger_left
      patch_2_attach: camera
      patch_2_size_m: 0.015
      patch_2_y_m: 0.025
      patch_3_name: finger_right
      patch_3_attach: camera
      patch_3_size_m: 0.015
      patch_3_y_m: -0.025
  track_left:
    kind: SsdTracker
    group: loop
    params:
      warp: affine
      pyramid_levels: 3
      patches: "tube_end:327,226,20,20; finger_left:250,144,20,20; finger_right:369,144,20,20"
  track_right:
    kind: SsdTracker
    group: loop
    params:
      warp: affine
      pyramid_levels: 3
      patches: "tube_end:274,226,20,20; finger_left:148,150,20,20; finger_right:255,147,20,20"
  servo:
    kind: ImageServo
    group: loop
    params:
      robot_patches: "finger_left finger_right"
      target_patch: tube_end
      camera1_xyz_m: "-0.3 0 0.25"
      camera1_quat_wxyz: "0.371748 -0.601501 0.601501 -0.371748"
      camera2_xyz_m: "-0.3 -0.1 0.25"
      camera2_quat_wxyz: "0.429941 -0.635609 0.561383 -0.309841"
      gain_per_s: 1.5
      max_speed_m_s: 0.03
      converge_speed_m_s: 0.0005
      converge_hold_s: 0.1
      body_frame: tool
      world_frame: world
  fusion:
    kind: TwistFusion
    group: loop
    params: {sensor_frame: sensor_left, priority: tactile, visual_timeout_s: 0.1, trigger: visual}
  left_calib:
    kind: TaxelCalibration
    group: loop
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5, crosstalk_ratio: 0.03}
  left_contacts:
    kind: ContactFeatures
    group: loop
    params: {threshold_pa: 150, noise_frames: 10, noise_k: 6}
  left_slip:
    kind: ShearSlip
    group: loop
    params: {slip_dr_m: 8.0e-6, slip_confirm_s: 0.02}
  right_calib:
    kind: TaxelCalibration
    group: loop
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5, crosstalk_ratio: 0.03}
  right_contacts:
    kind: ContactFeatures
    group: loop
    params: {threshold_pa: 150, noise_frames: 10, noise_k: 6}
  right_slip:
    kind: ShearSlip
    group: loop
    params: {slip_dr_m: 8.0e-6, slip_confirm_s: 0.02}
  supervisor:
    kind: GraspSupervisor
    group: loop
    params: {mode: grasp, desired_force_n: 1.0, two_finger_force_n: 0.3, force_tolerance: 0.05,
             contact_threshold_n: 0.1, approach_speed_m_s: 0.005, phi_threshold_rad: 0.017,
             finger1_sensor_id: 0, finger2_sensor_id: 1}
  optical:
    kind: PlantOptical
    group: loop
    params: {finger: 0, every: 4, dome_radius_px: 0, seed: 21}
  optical_forces:
    kind: OpticalThreeAxis
    group: loop
    params: {sensor_id: 0, dome_radius_px: 0, contact_force_n: 0.03, touch_force_n: 0.5,
             over_force_n: 1.8, dr_m: 2.0e-5}
  tservo:
    kind: TactileServo
    group: loop
  cloud:
    kind: PointCloud
    group: loop
record:
  path: runs/python_all_types.vtlog
  streams: [plant.tactile_left, left_calib.frames, plant.contact_truth_left, left_contacts.contacts, left_contacts.events, left_slip.contacts, plant.truth, plant.sensor_pose_left, plant.object_pose, camera.truth, track_left.patches, servo.twist, servo.status, servo.events, fusion.state, fusion.twist, supervisor.state, supervisor.gripper, supervisor.phase_events, optical.optical_truth, optical_forces.forces, tservo.status, cloud.cloud]
connections:
  - {from: plant.truth, to: camera.truth, capacity: 64, overflow: block}
  - {from: camera.frames, to: track_left.frames, capacity: 8, overflow: block}
  - {from: camera.frames_right, to: track_right.frames, capacity: 8, overflow: block}
  - {from: track_left.patches, to: servo.patches1, capacity: 8, overflow: block}
  - {from: track_right.patches, to: servo.patches2, capacity: 8, overflow: block}
  - {from: servo.status, to: supervisor.servo, capacity: 8, overflow: drop_oldest}
  - {from: servo.twist, to: fusion.visual, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.state, to: servo.state, capacity: 8, overflow: drop_oldest}
  - {from: plant.tactile_left, to: left_calib.raw, capacity: 64, overflow: block}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: left_slip.features, capacity: 64, overflow: block}
  - {from: plant.tactile_right, to: right_calib.raw, capacity: 64, overflow: block}
  - {from: right_calib.frames, to: right_contacts.frames, capacity: 64, overflow: block}
  - {from: right_contacts.contacts, to: right_slip.features, capacity: 64, overflow: block}
  - {from: left_slip.contacts, to: supervisor.contacts1, capacity: 64, overflow: block}
  - {from: right_slip.contacts, to: supervisor.contacts2, capacity: 8, overflow: drop_oldest}
  - {from: left_slip.events, to: supervisor.events, capacity: 64, overflow: block}
  - {from: right_slip.events, to: supervisor.events2, capacity: 64, overflow: block}
  - {from: supervisor.state, to: fusion.state, capacity: 8, overflow: drop_oldest}
  - {from: plant.sensor_pose_left, to: fusion.pose, capacity: 8, overflow: drop_oldest}
  - {from: fusion.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.gripper, to: plant.grasp, capacity: 8, overflow: drop_oldest}
  - {from: plant.truth, to: optical.truth, capacity: 64, overflow: block}
  - {from: optical.images, to: optical_forces.images, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: tservo.contacts, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: cloud.contacts, capacity: 64, overflow: block}
  - {from: plant.sensor_pose_left, to: cloud.sensor_pose, capacity: 8, overflow: drop_oldest}
  - {from: plant.object_pose, to: cloud.object, capacity: 8, overflow: drop_oldest}
