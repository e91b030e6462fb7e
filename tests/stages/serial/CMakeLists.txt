vtp_add_test(NAME crc_test SOURCES crc_test.cpp LIBS vtp::serial)
