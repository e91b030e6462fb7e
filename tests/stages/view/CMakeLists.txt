vtp_add_test(NAME foxglove_convert_test SOURCES foxglove_convert_test.cpp
             LIBS vtp::view_stages opencv_imgcodecs)
