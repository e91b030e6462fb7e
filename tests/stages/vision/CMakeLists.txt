vtp_add_test(NAME image_pool_test SOURCES image_pool_test.cpp LIBS vtp::vision)
vtp_add_test(NAME image_pool_concurrency_test SOURCES image_pool_concurrency_test.cpp LIBS vtp::vision
             LABELS concurrency)
vtp_add_test(NAME camera_model_test SOURCES camera_model_test.cpp LIBS vtp::vision)
vtp_add_test(NAME ros_camera_info_test SOURCES ros_camera_info_test.cpp LIBS vtp::vision)
vtp_add_test(NAME camera_sim_test SOURCES camera_sim_test.cpp LIBS vtp::stages)
# It calls libapriltag itself (tag36h11 as the reference family), so it links it itself:
# with shared libraries (the ASan build) vtp::marker's private libapriltag is not passed on.
vtp_add_test(NAME marker_detector_test SOURCES marker_detector_test.cpp
             LIBS vtp::marker opencv_imgcodecs ${VTP_APRILTAG})
vtp_add_test(NAME marker_pose_test SOURCES marker_pose_test.cpp LIBS vtp::stages)
vtp_add_test(NAME marker_cli_test SOURCES marker_cli_test.cpp
             LIBS vtp::stages nlohmann_json::nlohmann_json)
target_compile_definitions(marker_cli_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>"
                           VTP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(marker_cli_test vtpipe)
vtp_add_test(NAME ssd_photo_test SOURCES ssd_photo_test.cpp LIBS vtp::ssd)
vtp_add_test(NAME ssd_convergence_test SOURCES ssd_convergence_test.cpp LIBS vtp::ssd)
vtp_add_test(NAME video_source_test SOURCES video_source_test.cpp LIBS vtp::vision)
vtp_add_test(NAME ssd_camsim_test SOURCES ssd_camsim_test.cpp LIBS vtp::stages)
vtp_add_test(NAME ssd_tracker_stage_test SOURCES ssd_tracker_stage_test.cpp LIBS vtp::stages)
vtp_add_test(NAME ssd_track_cli_test SOURCES ssd_track_cli_test.cpp
             LIBS vtp::ssd nlohmann_json::nlohmann_json)
target_compile_definitions(ssd_track_cli_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>")
add_dependencies(ssd_track_cli_test vtpipe)
vtp_add_test(NAME marker_recall_test
             SOURCES marker_recall_test.cpp ../../testing/marker_conditions.cpp LIBS vtp::stages)
vtp_add_test(NAME camera_effects_test SOURCES camera_effects_test.cpp LIBS vtp::stages)
vtp_add_test(NAME vision_accuracy_sweep_test
             SOURCES vision_accuracy_sweep_test.cpp ../../testing/vision_accuracy_sweep.cpp
             LIBS vtp::stages)
vtp_add_test(NAME marker_edge_phase_test SOURCES marker_edge_phase_test.cpp LIBS vtp::stages)
