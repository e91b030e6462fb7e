# One library per stage area, then vtp::stages: the built-in catalog over all of them.
add_subdirectory(tactile)
add_subdirectory(vision)
add_subdirectory(vision/ssd)

vtp_add_library(NAME sim SOURCES sim/tactile_sim.cpp sim/tactile_sim_model.cpp sim/tactile_sim_params.cpp sim/tactile_contact_model.cpp sim/tactile_motion.cpp sim/tactile_nonidealities.cpp sim/optical_sim.cpp PUBLIC_LIBS vtp::pipeline vtp::tactile)
vtp_add_library(NAME io SOURCES io/frame_sink.cpp io/contact_sink.cpp PUBLIC_LIBS vtp::pipeline vtp::tactile)
# vtp::vision_sim: CameraSim (its own target, so vtp::sim stays free of OpenCV).
vtp_add_library(NAME vision_sim SOURCES sim/camera_sim.cpp sim/camera_sim_model.cpp sim/camera_sim_params.cpp sim/scene_renderer.cpp sim/scene_textures.cpp sim/scene_trajectory.cpp PUBLIC_LIBS vtp::pipeline vtp::vision)
vtp_add_library(NAME stages SOURCES builtin_catalog.cpp PUBLIC_LIBS vtp::sim vtp::io)
target_link_libraries(vtp_stages PUBLIC vtp::vision vtp::vision_sim)
target_link_libraries(vtp_stages PUBLIC vtp::ssd)
