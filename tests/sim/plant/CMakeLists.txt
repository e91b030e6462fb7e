vtp_add_test(NAME plant_model_test SOURCES plant_model_test.cpp LIBS vtp::plant_sim)
vtp_add_test(NAME plant_sim_test SOURCES plant_sim_test.cpp LIBS vtp::plant_sim)
vtp_add_test(NAME plant_graph_test SOURCES plant_graph_test.cpp LIBS vtp::stages)
vtp_add_test(NAME plant_camera_test SOURCES plant_camera_test.cpp LIBS vtp::stages)
