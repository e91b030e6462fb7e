vtp_add_test(NAME visual_servo_law_test SOURCES visual_servo_law_test.cpp LIBS vtp::fusion_visual)
vtp_add_test(NAME point_cloud_fit_test SOURCES point_cloud_fit_test.cpp LIBS vtp::fusion_visual)
vtp_add_test(NAME visual_stages_test SOURCES visual_stages_test.cpp LIBS vtp::fusion_visual)
vtp_add_test(NAME visual_catalog_test SOURCES visual_catalog_test.cpp LIBS vtp::stages)
