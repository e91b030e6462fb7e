vtp_add_test(NAME image_servo_law_test SOURCES image_servo_law_test.cpp LIBS vtp::stages)
vtp_add_test(NAME image_servo_test SOURCES image_servo_test.cpp LIBS vtp::stages)
vtp_add_test(NAME image_servo_scene_test SOURCES image_servo_scene_test.cpp LIBS vtp::stages vtp::ssd)
