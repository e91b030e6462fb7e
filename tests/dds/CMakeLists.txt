vtp_add_test(NAME dds_bytes_test SOURCES dds_bytes_test.cpp LIBS vtp::dds)
vtp_add_test(NAME dds_ros2_test SOURCES ros2_test.cpp idl_cdr.cpp LIBS vtp::stages vtp::dds_stages)
vtp_add_test(NAME dds_initial_peers_test SOURCES initial_peers_test.cpp LIBS vtp::dds)
add_executable(netns_peer netns_peer.cpp)
target_link_libraries(netns_peer PRIVATE vtp_build_flags vtp::dds vtp::schemas)
add_executable(netns_graph netns_graph.cpp)
target_link_libraries(netns_graph PRIVATE vtp_build_flags vtp::stages vtp::dds_stages vtp::wire)
add_test(NAME DdsNetns.TwoNamespacesOverUdp
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh $<TARGET_FILE:netns_peer>
                 $<TARGET_FILE:netns_graph>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(DdsNetns.TwoNamespacesOverUdp PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60
                     RUN_SERIAL TRUE)
vtp_add_test(NAME dds_subscriber_test SOURCES dds_subscriber_test.cpp LIBS vtp::dds vtp::schemas)
vtp_add_test(NAME dds_stages_test SOURCES dds_stages_test.cpp LIBS vtp::stages vtp::dds_stages)
add_test(NAME dds_echo_topics COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/echo_test.sh $<TARGET_FILE:vtpipe>
                                      ${PROJECT_SOURCE_DIR})
set_tests_properties(dds_echo_topics PROPERTIES LABELS dds TIMEOUT 120)
# Not under TSan (no "concurrency" label), like the other DDS tests: the uninstrumented
# Fast DDS library unlocks its mutexes where TSan cannot see them locked.
vtp_add_test(NAME dds_foreign_samples_test SOURCES dds_foreign_samples_test.cpp
             LIBS vtp::stages vtp::dds_stages nlohmann_json::nlohmann_json)
target_compile_definitions(dds_foreign_samples_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>")
add_dependencies(dds_foreign_samples_test vtpipe)
add_executable(fault_publisher fault_publisher.cpp)
target_link_libraries(fault_publisher PRIVATE vtp_build_flags vtp::stages vtp::dds_stages vtp::wire)
target_include_directories(fault_publisher PRIVATE ${PROJECT_SOURCE_DIR})
vtp_add_test(NAME dds_restart_test SOURCES dds_restart_test.cpp
             LIBS vtp::stages vtp::dds_stages vtp::schemas)
target_compile_definitions(dds_restart_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>"
                                                    FAULT_PUBLISHER_BINARY="$<TARGET_FILE:fault_publisher>")
add_dependencies(dds_restart_test vtpipe fault_publisher)
find_package(OpenSSL REQUIRED)
# DDS Security (docs/security.md): the file checks (gtest), and publisher, subscriber,
# unauthenticated and denied participants with a capture of the traffic, in a network
# namespace (root; skipped otherwise).
vtp_add_test(NAME dds_security_test SOURCES dds_security_test.cpp
             LIBS vtp::stages vtp::dds_stages vtp::schemas OpenSSL::Crypto)
target_compile_definitions(dds_security_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>")
add_dependencies(dds_security_test vtpipe)
add_executable(packet_capture packet_capture.cpp)
target_link_libraries(packet_capture PRIVATE vtp_build_flags)
add_test(NAME DdsNetns.Security
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/security_netns_test.sh $<TARGET_FILE:vtpipe>
                 $<TARGET_FILE:packet_capture> ${PROJECT_SOURCE_DIR})
set_tests_properties(DdsNetns.Security PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240 RUN_SERIAL TRUE
                     LABELS dds)
# Discovery through a Fast DDS discovery server in network namespaces without multicast
# (root; skipped otherwise): vtpipe's server and, when installed, fast-discovery-server.
add_executable(discovery_subscriber discovery_subscriber.cpp)
target_link_libraries(discovery_subscriber PRIVATE vtp_build_flags vtp::dds vtp::schemas)
add_test(NAME DdsNetns.DiscoveryServerWithoutMulticast
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/discovery_server_netns_test.sh
                 $<TARGET_FILE:vtpipe> $<TARGET_FILE:discovery_subscriber>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(DdsNetns.DiscoveryServerWithoutMulticast PROPERTIES
                     SKIP_RETURN_CODE 77 TIMEOUT 240 RUN_SERIAL TRUE LABELS dds)
vtp_add_test(NAME dds_discovery_server_test SOURCES discovery_server_test.cpp
             LIBS vtp::stages vtp::dds_stages vtp::dds)
