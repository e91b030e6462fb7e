vtp_add_test(NAME wire_type_test SOURCES wire_type_test.cpp LIBS vtp::wire)
vtp_add_test(NAME wire_alloc_test SOURCES wire_alloc_test.cpp LIBS vtp::wire)
