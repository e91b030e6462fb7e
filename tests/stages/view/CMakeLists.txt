vtp_add_test(NAME foxglove_convert_test SOURCES foxglove_convert_test.cpp
             LIBS vtp::view_stages opencv_imgcodecs)
# The `view:` section as the loader expands it (no server started).
vtp_add_test(NAME view_section_test SOURCES view_section_test.cpp LIBS vtp::stages)
