# The visuo-tactile framework paper's manipulation on the closed-loop plant: a 20 mm-radius
# cylinder (88 g) on the F/T mount, two flat 16×16 pads. The grasp supervisor (mode
# manipulate) sequences approach → make contact → reorient → two-finger contact → grasp
# force (1 N) → manipulate, and VisualServo follows its phase (mode by_phase):
#   approach: the left pad to 5 mm from the object (converged below 0.5 mm/s);
#   make contact … grasp force: maintain/adjust slides the left contact 10 mm up the
#     object to its desired point (0, r, 10 mm) in O, in S's x and y only;
#   manipulate: in-hand, the contact held in O and the object driven through the targets
#     (relative to where it was lifted from): up 20 mm, then +10 cm along x, y and z in
#     turn, then 30° about z and 20° about y, a new target every 3 s; then it holds.
# The twist (left sensor's, in W) reaches the plant and DDS (geometry_msgs/TwistStamped
# on rt/vtp/twist). The object pose comes from a simulated camera 0.5 m above the mount
# (PlantCamera, 31 Hz, 640×480, f 600 px, noise σ 2, area-sampled 2×2) reading a 30 mm
# AprilTag 36h11 on the cylinder's top cap (z = 50 mm in O) with MarkerPose (the default path,
# edge-refined corners, tracking); X_WC here and in PlantCamera are the same pose
# (looking straight down: camera x = world x, z = −world z).
name: seed_visuotactile_manipulation
clock: simulated
groups:
  loop: {wait: park}
  vision: {wait: park}     # camera rendering and marker detection off the control thread
stages:
  plant:
    kind: PlantSim
    group: loop
    params: {control_rate_hz: 250, object: cylinder, object_radius_m: 0.02, object_height_m: 0.1,
             fingertip: flat, opening_m: 0.06, friction_coefficient: 0.8,
             tool_x_m: -0.08, tool_y_m: 0.0, tool_z_m: 0.09, seed: 41}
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
  vservo:
    kind: VisualServo
    group: loop
    params: {mode: by_phase, approach_point_o_m: "-0.0375 0.02 -0.0375",
             approach_direction_o: "0 -1 0", standoff_m: 0.005,
             contact_target_o_m: "0 0.02 0.01", position_gain_per_s: 3,
             orientation_gain_per_s: 3, max_speed_m_s: 0.1, max_angular_speed_rad_s: 0.6,
             body_frame: sensor_left,
             target_schedule: [0, 0, 0, 0.02, 0, 0, 0,
                               3, 0.1, 0, 0.02, 0, 0, 0,
                               6, 0.1, 0.1, 0.02, 0, 0, 0,
                               9, 0.1, 0.1, 0.12, 0, 0, 0,
                               12, 0.1, 0.1, 0.12, 0, 0, 0.5236,
                               15, 0.1, 0.1, 0.12, 0, 0.3491, 0.5236]}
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
    params: {mode: manipulate, desired_force_n: 1.0, two_finger_force_n: 0.3,
             force_tolerance: 0.05, contact_threshold_n: 0.1, approach_speed_m_s: 0.005,
             phase_timeout_s: 15, finger1_sensor_id: 0, finger2_sensor_id: 1}
publish:
  - {from: fusion.twist, topic: vtp/twist, ros2: true}
record:                    # for `vtpipe plot runs/seed_visuotactile_manipulation.vtlog --out runs/seed_visuotactile_manipulation`
  path: runs/seed_visuotactile_manipulation.vtlog
  streams: [marker.poses, plant.truth, supervisor.phase_events, supervisor.gripper, supervisor.state, left_slip.contacts, right_slip.contacts, fusion.twist]
connections:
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
  - {from: left_slip.contacts, to: vservo.contacts, capacity: 64, overflow: block}
  - {from: plant.truth, to: camera.truth, capacity: 64, overflow: drop_oldest}
  - {from: camera.frames, to: marker.frames, capacity: 4, overflow: block}
  - {from: marker.poses, to: vservo.object, capacity: 8, overflow: drop_oldest}
  - {from: plant.sensor_pose_left, to: vservo.sensor_pose, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.state, to: vservo.state, capacity: 8, overflow: drop_oldest}
  - {from: vservo.status, to: supervisor.servo, capacity: 8, overflow: drop_oldest}
  - {from: vservo.twist, to: fusion.visual, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.state, to: fusion.state, capacity: 8, overflow: drop_oldest}
  - {from: plant.sensor_pose_left, to: fusion.pose, capacity: 8, overflow: drop_oldest}
  - {from: fusion.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.gripper, to: plant.grasp, capacity: 8, overflow: drop_oldest}
