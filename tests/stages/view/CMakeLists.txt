vtp_add_test(NAME foxglove_convert_test SOURCES foxglove_convert_test.cpp
             LIBS vtp::view_stages opencv_imgcodecs)
# The `view:` section as the loader expands it (no server started).
vtp_add_test(NAME view_section_test SOURCES view_section_test.cpp LIBS vtp::stages)
find_package(Boost 1.74 REQUIRED)
# View in a running graph with real WebSocket clients (tests/view's Beast client);
# threaded (the server's I/O thread, the clients), so under ThreadSanitizer too.
vtp_add_test(NAME view_stage_test SOURCES view_stage_test.cpp ../../view/ws_test_client.cpp
             LIBS vtp::stages Boost::headers nlohmann_json::nlohmann_json Threads::Threads
             LABELS concurrency)
if(VTP_SANITIZE MATCHES "thread" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(view_stage_test PRIVATE -Wno-tsan)  # asio's fence (view/CMakeLists.txt)
endif()
if(VTP_SANITIZE MATCHES "address" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Beast's HTTP parser, maybe-uninitialized under ASan/UBSan only (view/CMakeLists.txt)
  target_compile_options(view_stage_test PRIVATE -Wno-maybe-uninitialized)
endif()
