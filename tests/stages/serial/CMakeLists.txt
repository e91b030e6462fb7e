vtp_add_test(NAME crc_test SOURCES crc_test.cpp LIBS vtp::serial)
vtp_add_test(NAME dsacon32m_decoder_test SOURCES dsacon32m_decoder_test.cpp LIBS vtp::serial)
vtp_add_test(NAME framed_decoder_test SOURCES framed_decoder_test.cpp LIBS vtp::serial)
