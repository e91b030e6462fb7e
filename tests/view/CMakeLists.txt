find_package(Boost 1.74 REQUIRED)
# The server's pure parts: base64, the protocol's messages, ParseListenAddress.
vtp_add_test(NAME view_protocol_test SOURCES protocol_test.cpp
             LIBS vtp::view nlohmann_json::nlohmann_json)
# A real server on port 0 and real Beast WebSocket clients; threaded (I/O thread,
# publishers), so under ThreadSanitizer with `make tsan`.
vtp_add_test(NAME view_server_test
             SOURCES ws_test_client.cpp server_test.cpp bad_input_test.cpp load_test.cpp
             LIBS vtp::view Boost::headers nlohmann_json::nlohmann_json Threads::Threads
             LABELS concurrency)
if(VTP_SANITIZE MATCHES "thread" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(view_server_test PRIVATE -Wno-tsan)  # asio's fence (view/CMakeLists.txt)
endif()
if(VTP_SANITIZE MATCHES "address" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Beast's HTTP parser, maybe-uninitialized under ASan/UBSan only (view/CMakeLists.txt)
  target_compile_options(view_server_test PRIVATE -Wno-maybe-uninitialized)
  target_compile_options(view_protocol_test PRIVATE -Wno-maybe-uninitialized)
endif()

# The official Foxglove client (@foxglove/ws-protocol and protobufjs from tests/view/node,
# installed by scripts/setup) against the live view of a running graph, compared with the
# same graph's recording. It runs the vtpipe binary, so not in the sanitizer builds (the
# server's own tests above run there).
if(NOT VTP_SANITIZE)
  find_program(VTP_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  add_test(NAME foxglove_client_graph
           COMMAND ${VTP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/node/graph_client_test.py
                   $<TARGET_FILE:vtpipe> ${PROJECT_SOURCE_DIR}/python/tests/graphs/all_types.yaml)
  set_tests_properties(foxglove_client_graph PROPERTIES LABELS "view;node" TIMEOUT 300)
  # The built-in page in headless Chromium (label browser; skipped without chromium).
  add_subdirectory(browser)
endif()
