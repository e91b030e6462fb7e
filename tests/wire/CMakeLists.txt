vtp_add_test(NAME wire_type_test SOURCES wire_type_test.cpp LIBS vtp::wire)
vtp_add_test(NAME wire_alloc_test SOURCES wire_alloc_test.cpp LIBS vtp::wire)
vtp_add_test(NAME wire_codec_encode_test SOURCES wire_codec_encode_test.cpp LIBS vtp::wire)
vtp_add_test(NAME wire_codec_decode_test SOURCES wire_codec_decode_test.cpp LIBS vtp::wire)
