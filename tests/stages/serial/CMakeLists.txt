# stages/serial on real pseudo-terminals (tests/stages/serial/fake_device.h). The tests
# with reader and writer threads carry the label "concurrency" (run again under TSan).
add_library(vtp_test_fake_serial_device STATIC fake_device.cpp)
target_include_directories(vtp_test_fake_serial_device PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vtp_test_fake_serial_device PRIVATE vtp_build_flags PUBLIC util Threads::Threads)
vtp_add_test(NAME serial_port_test SOURCES serial_port_test.cpp
             LIBS vtp::serial vtp_test_fake_serial_device LABELS concurrency)
vtp_add_test(NAME csv_decoder_test SOURCES csv_decoder_test.cpp LIBS vtp::serial)
vtp_add_test(NAME serial_tactile_test SOURCES serial_tactile_test.cpp
             LIBS vtp::serial vtp_test_fake_serial_device LABELS concurrency)
# graphs/serial_tactile.yaml against a fake device.
vtp_add_test(NAME serial_graph_test SOURCES serial_graph_test.cpp
             LIBS vtp::stages vtp_test_fake_serial_device LABELS concurrency)
# The decoders against independent encoders (dsacon32m_encoder.h, framed_encoder.h).
vtp_add_test(NAME crc_test SOURCES crc_test.cpp LIBS vtp::serial)
vtp_add_test(NAME dsacon32m_decoder_test SOURCES dsacon32m_decoder_test.cpp LIBS vtp::serial)
vtp_add_test(NAME framed_decoder_test SOURCES framed_decoder_test.cpp LIBS vtp::serial)
# The device-clock estimator on synthetic clocks (drift, offset, jitter, bursts, wraps).
