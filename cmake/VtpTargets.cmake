# Helpers shared by every module's CMakeLists.

# Warnings (as errors) and sanitizers apply to project code only, through this target.
add_library(vtp_build_flags INTERFACE)
target_compile_options(vtp_build_flags INTERFACE -Wall -Wextra -Werror)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports std::string concatenation under -O3 as overlapping memcpy, a known
  # false positive (GCC bug 105329); every other warning stays an error.
  target_compile_options(vtp_build_flags INTERFACE -Wno-restrict)
endif()
if(VTP_SANITIZE)
  target_compile_options(vtp_build_flags INTERFACE -fsanitize=${VTP_SANITIZE}
                                                   -fno-omit-frame-pointer -g)
  target_link_options(vtp_build_flags INTERFACE -fsanitize=${VTP_SANITIZE})
endif()

# vtp_add_library(NAME name SOURCES ... PUBLIC_LIBS ... PRIVATE_LIBS ...)
# Makes library vtp_<name> with alias vtp::<name>, installed and exported.
function(vtp_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(vtp_${ARG_NAME} ${ARG_SOURCES})
  add_library(vtp::${ARG_NAME} ALIAS vtp_${ARG_NAME})
  set_target_properties(vtp_${ARG_NAME} PROPERTIES EXPORT_NAME ${ARG_NAME})
  target_include_directories(vtp_${ARG_NAME} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/vtpipe>)
  target_link_libraries(vtp_${ARG_NAME} PUBLIC ${ARG_PUBLIC_LIBS}
                        PRIVATE $<BUILD_INTERFACE:vtp_build_flags> ${ARG_PRIVATE_LIBS})
  set_property(GLOBAL APPEND PROPERTY VTP_EXPORTED_TARGETS vtp_${ARG_NAME})
endfunction()

# vtp_add_test(NAME name SOURCES ... LIBS ... [LABELS ...])
function(vtp_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE vtp_build_flags ${ARG_LIBS} GTest::gtest_main
                        GTest::gmock)
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  include(GoogleTest)
  gtest_discover_tests(${ARG_NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
  # `make tsan` builds only these (target concurrency_tests), not the whole tree.
  if("concurrency" IN_LIST ARG_LABELS)
    if(NOT TARGET concurrency_tests)
      add_custom_target(concurrency_tests)
    endif()
    add_dependencies(concurrency_tests ${ARG_NAME})
  endif()
endfunction()

# vtp_add_bench(NAME name SOURCES ... LIBS ...)
function(vtp_add_bench)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE vtp_build_flags ${ARG_LIBS} benchmark::benchmark)
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  set_property(GLOBAL APPEND PROPERTY VTP_BENCHMARKS ${ARG_NAME})
endfunction()
