vtp_add_test(NAME header_convert_test SOURCES header_convert_test.cpp LIBS vtp::schemas)
