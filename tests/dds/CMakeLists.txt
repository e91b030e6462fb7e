vtp_add_test(NAME dds_bytes_test SOURCES dds_bytes_test.cpp LIBS vtp::dds)
vtp_add_test(NAME dds_subscriber_test SOURCES dds_subscriber_test.cpp LIBS vtp::dds vtp::schemas)
vtp_add_test(NAME dds_stages_test SOURCES dds_stages_test.cpp LIBS vtp::stages vtp::dds_stages)
add_test(NAME dds_echo_topics COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/echo_test.sh $<TARGET_FILE:vtpipe>
                                      ${PROJECT_SOURCE_DIR})
set_tests_properties(dds_echo_topics PROPERTIES LABELS dds TIMEOUT 120)
