vtp_add_test(NAME log_format_test SOURCES log_format_test.cpp LIBS vtp::record vtp::schemas)
