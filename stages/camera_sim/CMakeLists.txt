# vtp::vision_sim: CameraSim (scenes, textures, trajectories) and the plant's camera. Its
# own library, so vtp::sim and vtp::plant_sim stay free of OpenCV.
vtp_add_library(NAME vision_sim
  SOURCES camera_sim.cpp camera_sim_model.cpp camera_sim_params.cpp scene_renderer.cpp
          scene_textures.cpp scene_trajectory.cpp plant_camera.cpp camera_effects.cpp
  PUBLIC_LIBS vtp::pipeline vtp::vision vtp::image_servo
  HEADERS_OF plant_sim sim supervisor fusion)
