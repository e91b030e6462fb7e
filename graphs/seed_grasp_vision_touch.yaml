# The grasping paper's experiment on the closed-loop plant: a 10 mm tube stands on an F/T
# mount; the gripper (cylindrical fingertips, ρ = 20 mm, 16×8 arrays wrapped round them)
# starts 6 cm away. Vision brings the left fingertip to 5 mm from the tube (VisualServo
# approach on the object pose, 4 mm off the tube's centre line so that the contact lands
# at φ ≈ 9°); below 0.5 mm/s for 0.1 s the supervisor switches to touch: make contact
# (guarded move along the grasp axis) → reorient (roll until |φ| < 1°) → two-finger
# contact (both at F_c = 0.3 N) → grasp force (F_des = 1 N within 5 %) → maintain.
# Its twist is published over DDS as geometry_msgs/TwistStamped on rt/vtp/twist.
#
# Substitution (docs/experiments.md): the object pose comes from the plant's perfect
# tracker (`object_pose`, 31 Hz) instead of stereo SSD on rendered frames.
# The baseline (the paper's "servo float"): tests/experiments run the same scene with
# `supervisor` replaced by ServoFloatGrasp (stages/sim/servo_float.h).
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
             contact_stiffness_n_m: 1000, tool_x_m: -0.06, tool_y_m: -0.01, tool_z_m: 0.08,
             opening_m: 0.04, seed: 21}
  vservo:
    kind: VisualServo
    group: loop
    params: {mode: approach, approach_point_o_m: "0.004 0.005 -0.0375", approach_direction_o: "0 -1 0",
             standoff_m: 0.005, position_gain_per_s: 2, max_speed_m_s: 0.03,
             body_frame: sensor_left, converged_speed_m_s: 0.0005, converged_hold_s: 0.1}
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
publish:
  - {from: fusion.twist, topic: vtp/twist, ros2: true}
record:                    # for `vtpipe plot runs/seed_grasp_vision_touch.vtlog --out runs/seed_grasp_vision_touch`
  path: runs/seed_grasp_vision_touch.vtlog
  streams: [plant.truth, supervisor.phase_events, supervisor.gripper, supervisor.state, left_slip.contacts, right_slip.contacts, fusion.twist]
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
  - {from: plant.object_pose, to: vservo.object, capacity: 8, overflow: drop_oldest}
  - {from: plant.sensor_pose_left, to: vservo.sensor_pose, capacity: 8, overflow: drop_oldest}
  - {from: vservo.status, to: supervisor.servo, capacity: 8, overflow: drop_oldest}
  - {from: vservo.twist, to: fusion.visual, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.state, to: fusion.state, capacity: 8, overflow: drop_oldest}
  - {from: plant.sensor_pose_left, to: fusion.pose, capacity: 8, overflow: drop_oldest}
  - {from: fusion.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.gripper, to: plant.grasp, capacity: 8, overflow: drop_oldest}
