vtp_add_test(NAME grasp_phase_machine_test SOURCES grasp_phase_machine_test.cpp LIBS vtp::supervisor)
vtp_add_test(NAME grasp_supervisor_test SOURCES grasp_supervisor_test.cpp LIBS vtp::supervisor)
vtp_add_test(NAME grasp_supervisor_catalog_test SOURCES grasp_supervisor_catalog_test.cpp LIBS vtp::stages)
vtp_add_test(NAME grasp_convert_test SOURCES grasp_convert_test.cpp LIBS vtp::wire)
