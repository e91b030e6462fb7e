vtp_add_test(NAME tactile_sim_test SOURCES tactile_sim_test.cpp LIBS vtp::stages)
vtp_add_test(NAME frame_sink_test SOURCES frame_sink_test.cpp LIBS vtp::stages)
