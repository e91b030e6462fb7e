# The live view: an HTTP + WebSocket server speaking the Foxglove WebSocket protocol,
# serving the built-in web page (view/web/, embedded at build time) on the same port.
find_package(Boost 1.74 REQUIRED)

# Every file under web/ becomes one entry of BuiltinWebFiles() in a generated source;
# editing a file regenerates it, adding one reconfigures (CONFIGURE_DEPENDS).
file(GLOB_RECURSE vtp_view_web_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
set(vtp_view_web_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_files.cpp)
add_custom_command(
  OUTPUT ${vtp_view_web_cpp}
  COMMAND ${CMAKE_COMMAND} -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web -DOUT=${vtp_view_web_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${vtp_view_web_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding view/web/ into web_files.cpp"
  VERBATIM)

vtp_add_library(NAME view
  SOURCES foxglove_server.cpp client_session.cpp server_core.cpp protocol.cpp base64.cpp
          ${vtp_view_web_cpp}
  # Header-only, so in the build tree only (as pipeline/ does): the installed package's
  # export of vtp::view then needs neither Boost nor nlohmann-json.
  PRIVATE_LIBS $<BUILD_INTERFACE:Boost::headers> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
               Threads::Threads)

install(DIRECTORY web/ DESTINATION share/vtpipe/web)

# Asio's handler completion has a std::atomic_thread_fence, which GCC reports under
# ThreadSanitizer (-Wtsan); the hand-offs between threads go through asio's mutexes.
if(VTP_SANITIZE MATCHES "thread" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(vtp_view PRIVATE -Wno-tsan)
endif()
# GCC 12 under -fsanitize=address,undefined reports Boost.Beast 1.74's HTTP parser
# (boost::optional in basic_parser.hpp) as maybe-uninitialized: a false positive of the
# sanitized build only (the Release and TSan builds keep the warning as an error).
if(VTP_SANITIZE MATCHES "address" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(vtp_view PRIVATE -Wno-maybe-uninitialized)
endif()
