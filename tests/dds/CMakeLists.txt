vtp_add_test(NAME dds_bytes_test SOURCES dds_bytes_test.cpp LIBS vtp::dds)
