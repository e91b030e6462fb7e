# CameraSim alone: a stereo pair (10 cm baseline) at 30 Hz watching a 40 mm AprilTag
# 36h11 on an object that sways ±5 cm at 0.5 m, with a textured patch at the object's end
# and two fingertip patches closing in. Frames and truth go nowhere: connect a MarkerPose
# or SsdTracker to camera.frames / camera.frames_right (see graphs/marker_pose.yaml).
name: camera_sim
clock: simulated
groups:
  vision: {wait: park}
stages:
  camera:
    kind: CameraSim
    group: vision
    params:
      rate_hz: 30
      seed: 1
      focal_length_px: 600
      stereo: true
      stereo_baseline_m: 0.1
      stereo_vergence_rad: 0.1
      noise_sigma: 2
      marker_dictionary: DICT_APRILTAG_36h11
      marker_id: 0
      marker_size_m: 0.04
      object_z_m: 0.5
      object_motion: sinusoidal
      object_amplitude_x_m: 0.05
      object_period_s: 4
      patch_1_name: object_end
      patch_1_x_m: 0.06
      patch_2_name: left_tip
      patch_2_attach: camera
      patch_2_motion: linear
      patch_2_x_m: -0.08
      patch_2_y_m: 0.06
      patch_2_z_m: 0.45
      patch_2_velocity_x_m_s: 0.01
      patch_3_name: right_tip
      patch_3_texture: checker
      patch_3_texels: 6
      patch_3_attach: camera
      patch_3_motion: linear
      patch_3_x_m: 0.12
      patch_3_y_m: 0.06
      patch_3_z_m: 0.45
      patch_3_velocity_x_m_s: -0.01
