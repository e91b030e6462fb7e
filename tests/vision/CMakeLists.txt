vtp_add_test(NAME image_servo_law_test SOURCES image_servo_law_test.cpp LIBS vtp::stages)
