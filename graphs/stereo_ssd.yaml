# Stereo SSD servoing (the grasping paper's visual phase, issue 4): one stereo CameraSim
# (W = the left camera; the right one 0.1 m along +x, toed in by 0.2 rad) sees a static
# object with a textured patch at its end and two textured fingertip patches; an
# SsdTracker per camera follows the three patches; ImageServo drives the midpoint of the
# fingertips onto the object's end: e = [r1 − t1; r2 − t2], v = −λ J⁺e.
#
# Open loop: no plant exists yet (issue 6 closes the loop with PlantSim, which moves the
# fingertips by `servo.twist`). Here the fingertips follow a scripted trajectory instead —
# 50 mm below the object's end (image down) and 30 mm nearer the cameras, swinging ±30 mm
# vertically with a 6 s period — so the error does not go to zero; the twist shows what
# the plant would be told: up and away from the cameras, its vertical part following the
# swing. `servo.status` carries |e|, the depth and σ_min of J each frame.
#
# Boxes are 20 px squares about each patch's first-frame centre (left: object_end
# 391.5 239.5, finger_left 364.2 303.3, finger_right 428.0 303.3; right: 392.0 239.5,
# 357.1 302.9, 421.3 304.2).
name: stereo_ssd
clock: simulated
groups:
  vision: {wait: park}
stages:
  camera:
    kind: CameraSim
    group: vision
    params:
      stereo: true
      stereo_baseline_m: 0.1
      stereo_vergence_rad: 0.2
      rate_hz: 30
      noise_sigma: 2
      supersample: 2
      marker_x_m: -0.05
      patch_1_name: object_end
      patch_1_x_m: 0.06
      patch_2_name: finger_left
      patch_2_attach: camera
      patch_2_motion: sinusoidal
      patch_2_x_m: 0.035
      patch_2_y_m: 0.05
      patch_2_z_m: 0.47
      patch_2_amplitude_y_m: 0.03
      patch_2_period_s: 6
      patch_3_name: finger_right
      patch_3_attach: camera
      patch_3_motion: sinusoidal
      patch_3_x_m: 0.085
      patch_3_y_m: 0.05
      patch_3_z_m: 0.47
      patch_3_amplitude_y_m: 0.03
      patch_3_period_s: 6
  track_left:
    kind: SsdTracker
    group: vision
    params:
      warp: affine
      pyramid_levels: 3
      patches: "object_end:382,230,20,20; finger_left:354,293,20,20; finger_right:418,293,20,20"
  track_right:
    kind: SsdTracker
    group: vision
    params:
      warp: affine
      pyramid_levels: 3
      patches: "object_end:382,230,20,20; finger_left:347,293,20,20; finger_right:411,294,20,20"
  servo:
    kind: ImageServo
    group: vision
    params:
      robot_patches: "finger_left finger_right"
      target_patch: object_end
      camera1_xyz_m: "0 0 0"
      camera1_quat_wxyz: "1 0 0 0"
      camera2_xyz_m: "0.1 0 0"
      camera2_quat_wxyz: "0.9950041652780258 0 -0.09983341664682815 0"
      gain_per_s: 2
      max_speed_m_s: 0.05
      converge_speed_m_s: 0.0005
      converge_hold_s: 0.2
connections:
  - {from: camera.frames, to: track_left.frames, capacity: 8, overflow: block}
  - {from: camera.frames_right, to: track_right.frames, capacity: 8, overflow: block}
  - {from: track_left.patches, to: servo.patches1, capacity: 8, overflow: block}
  - {from: track_right.patches, to: servo.patches2, capacity: 8, overflow: block}
