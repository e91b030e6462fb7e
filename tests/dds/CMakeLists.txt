vtp_add_test(NAME dds_bytes_test SOURCES dds_bytes_test.cpp LIBS vtp::dds)
vtp_add_test(NAME dds_ros2_test SOURCES ros2_test.cpp idl_cdr.cpp LIBS vtp::ros2_out)
