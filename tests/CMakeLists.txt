# The tests mirror the tree, in the same order as the top-level CMakeLists.txt.
add_subdirectory(pipeline)
add_subdirectory(record)
add_subdirectory(dds)
add_subdirectory(view)
add_subdirectory(stages/tactile)
add_subdirectory(stages/serial)
add_subdirectory(stages/vision)
add_subdirectory(stages/fusion)
add_subdirectory(stages/supervisor)
add_subdirectory(stages/visual_servo)
add_subdirectory(stages/image_servo)
add_subdirectory(stages/plant)
add_subdirectory(schemas)
add_subdirectory(wire)
add_subdirectory(stages/view)
add_subdirectory(apps/plot)
add_subdirectory(experiments)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_subdirectory(fuzz)
endif()

# The installed package works for another application (not under sanitizers: the
# example is built without them).
if(NOT VTP_SANITIZE)
  add_test(NAME install_find_package
           COMMAND ${PROJECT_SOURCE_DIR}/tests/install/install_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 300)
endif()
