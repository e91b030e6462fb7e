# The grasping paper's experiment on the closed-loop plant: a 10 mm tube stands on an F/T
# mount; the gripper (cylindrical fingertips, ρ = 20 mm, 16×8 arrays wrapped round them)
# starts 6 cm away and 7 cm above the target. A stereo camera (PlantCamera: CameraSim
# rendered from the plant, 31 Hz, noise σ = 2) sees a textured patch on the tube's end
# and one beside each fingertip; an SsdTracker per camera follows the three patches and
# ImageServo drives the fingertips' midpoint (the tool) onto the end's patch — placed
# 4 mm off the tube's axis and 10 mm toward the right finger, as an imprecise visual
# target would be, so the left fingertip ends 5 mm from the tube and touches at φ ≈ −8°.
# Below 0.5 mm/s for 0.1 s the supervisor switches to touch (ImageServo's twist goes to
# zero outside approach): make contact (guarded move along the grasp axis) → reorient
# (roll until |φ| < 1°) → two-finger contact (both at F_c = 0.3 N) → grasp force
# (F_des = 1 N within 5 %) → maintain. The twist is published over DDS as
# geometry_msgs/TwistStamped on rt/vtp/twist.
#
# The baseline (the paper's "servo float"): tests/experiments runs the same scene with
# `supervisor` replaced by ServoFloatGrasp (stages/plant/servo_float.h).
name: seed_grasp_vision_touch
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
  # The arrays have no calibration file: their nominal gain (4000 counts/N on 5 mm taxels),
  # crosstalk and the datasheet's exponential saturation (p_sat 50 kPa), inverted; read as
  # linear they read 3-6 % low and the grasp force ran 1.03-1.06 N (docs/experiments.md).
  left_calib:
    kind: TaxelCalibration
    group: loop
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5, crosstalk_ratio: 0.03,
             saturation_pressure_pa: 50000}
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
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5, crosstalk_ratio: 0.03,
             saturation_pressure_pa: 50000}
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
publish:
  - {from: fusion.twist, topic: vtp/twist, ros2: true}
record:                    # for `vtpipe plot runs/seed_grasp_vision_touch.vtlog --out runs/seed_grasp_vision_touch`
  path: runs/seed_grasp_vision_touch.vtlog
  streams: [plant.truth, supervisor.phase_events, supervisor.gripper, supervisor.state, left_slip.contacts, right_slip.contacts, fusion.twist]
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
