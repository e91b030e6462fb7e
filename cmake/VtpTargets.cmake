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

# The layering, enforced by the compiler: a library's include path holds its own folder
# and the folders of the libraries it links (or reads the headers of), nothing else. Each
# library gets an include root of its own in the build tree, holding one symbolic link,
# <root>/<folder> -> the source folder, so "#include \"stages/vision/x.h\"" compiles in
# a library only when it may use stages/vision. .ci/check_layering checks the same rule
# on the sources (tests, benches and examples sit above everything and see the repo root).
function(vtp_include_root name folder out)
  set(root ${PROJECT_BINARY_DIR}/include_roots/${name})
  if(NOT IS_SYMLINK ${root}/${folder})
    get_filename_component(parent ${root}/${folder} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  endif()
  set(${out} ${root} PARENT_SCOPE)
endfunction()

# vtp_add_library(NAME name SOURCES ... PUBLIC_LIBS ... PRIVATE_LIBS ...
#                 [HEADERS_OF name ...] [NOT_INSTALLED])
# Makes library vtp_<name> with alias vtp::<name> from the sources of the calling folder,
# installed and exported unless NOT_INSTALLED. HEADERS_OF names libraries (without vtp::)
# whose plain payload headers it reads without linking them.
function(vtp_add_library)
  cmake_parse_arguments(ARG "NOT_INSTALLED" "NAME" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS;HEADERS_OF"
                        ${ARGN})
  add_library(vtp_${ARG_NAME} ${ARG_SOURCES})
  add_library(vtp::${ARG_NAME} ALIAS vtp_${ARG_NAME})
  set_target_properties(vtp_${ARG_NAME} PROPERTIES EXPORT_NAME ${ARG_NAME})
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  vtp_include_root(${ARG_NAME} ${folder} root)
  set_property(GLOBAL PROPERTY VTP_FOLDER_OF_${ARG_NAME} ${folder})
  target_include_directories(vtp_${ARG_NAME} PUBLIC
    $<BUILD_INTERFACE:${root}> $<INSTALL_INTERFACE:include/vtpipe>)
  foreach(other IN LISTS ARG_HEADERS_OF)
    target_include_directories(vtp_${ARG_NAME} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include_roots/${other}>)
  endforeach()
  target_link_libraries(vtp_${ARG_NAME} PUBLIC ${ARG_PUBLIC_LIBS}
                        PRIVATE $<BUILD_INTERFACE:vtp_build_flags> ${ARG_PRIVATE_LIBS})
  if(NOT ARG_NOT_INSTALLED)
    set_property(GLOBAL APPEND PROPERTY VTP_EXPORTED_TARGETS vtp_${ARG_NAME})
  endif()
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
