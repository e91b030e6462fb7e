vtp_add_test(NAME ssd_photo_test SOURCES ssd_photo_test.cpp LIBS vtp::ssd)
vtp_add_test(NAME ssd_convergence_test SOURCES ssd_convergence_test.cpp LIBS vtp::ssd)
