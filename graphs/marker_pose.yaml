# A simulated camera looking at a 40 mm AprilTag 36h11 on a moving object, the marker
# pose stage (the default detection path: aruco then libapriltag to acquire, libapriltag in the
# regions of known tags when tracking; edge-refined corners) and a sink printing
# one pose a second.   vtpipe run graphs/marker_pose.yaml --duration 3
name: marker_pose
clock: realtime
groups:
  vision: {wait: park}
stages:
  camera:
    kind: CameraSim
    group: vision
    params: {rate_hz: 30, width_px: 640, height_px: 480, focal_length_px: 600,
             marker_dictionary: DICT_APRILTAG_36h11, marker_id: 3, marker_size_m: 0.04,
             object_z_m: 0.5, object_roll_rad: 0.35, object_motion: sinusoidal,
             object_amplitude_x_m: 0.05, object_amplitude_pitch_rad: 0.2, object_period_s: 4,
             noise_sigma: 2, patch_1_name: ""}
  marker:
    kind: MarkerPose
    group: vision
    params: {detector: apriltag, dictionary: DICT_APRILTAG_36h11, marker_size_m: 0.04,
             marker_ids: "3", object: tube, X_WC: "0,0,0,0,0,0", tracking: true}
  sink:
    kind: MarkerPoseSink
    group: vision
    params: {print_every: 30}
connections:
  - {from: camera.frames, to: marker.frames, capacity: 8, overflow: drop_oldest}
  - {from: marker.poses, to: sink.poses, capacity: 64, overflow: block}
