vtp_add_test(NAME image_pool_test SOURCES image_pool_test.cpp LIBS vtp::vision)
vtp_add_test(NAME image_pool_concurrency_test SOURCES image_pool_concurrency_test.cpp LIBS vtp::vision
             LABELS concurrency)
vtp_add_test(NAME camera_model_test SOURCES camera_model_test.cpp LIBS vtp::vision)
vtp_add_test(NAME camera_sim_test SOURCES camera_sim_test.cpp LIBS vtp::stages)
vtp_add_test(NAME marker_detector_test SOURCES marker_detector_test.cpp LIBS vtp::marker opencv_imgcodecs)
vtp_add_test(NAME marker_pose_test SOURCES marker_pose_test.cpp LIBS vtp::stages)
vtp_add_test(NAME marker_cli_test SOURCES marker_cli_test.cpp LIBS vtp::stages)
target_compile_definitions(marker_cli_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>"
                           VTP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(marker_cli_test vtpipe)
