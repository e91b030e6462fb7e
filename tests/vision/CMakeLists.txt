vtp_add_test(NAME marker_detector_test SOURCES marker_detector_test.cpp LIBS vtp::marker opencv_imgcodecs)
