vtp_add_test(NAME clock_sync_test SOURCES clock_sync_test.cpp LIBS vtp::serial)
