vtp_add_test(NAME image_pool_test SOURCES image_pool_test.cpp LIBS vtp::vision)
vtp_add_test(NAME image_pool_concurrency_test SOURCES image_pool_concurrency_test.cpp LIBS vtp::vision
             LABELS concurrency)
vtp_add_test(NAME camera_model_test SOURCES camera_model_test.cpp LIBS vtp::vision)
vtp_add_test(NAME camera_sim_test SOURCES camera_sim_test.cpp LIBS vtp::stages)
vtp_add_test(NAME video_source_test SOURCES video_source_test.cpp LIBS vtp::vision)
vtp_add_test(NAME ssd_photo_test SOURCES ssd_photo_test.cpp LIBS vtp::ssd)
vtp_add_test(NAME ssd_convergence_test SOURCES ssd_convergence_test.cpp LIBS vtp::ssd)
