add_subdirectory(pipeline)
add_subdirectory(stages)
add_subdirectory(schemas)
add_subdirectory(dds)
add_subdirectory(io)

# The installed package works for another application (not under sanitizers: the
# example is built without them).
if(NOT VTP_SANITIZE)
  add_test(NAME install_find_package
           COMMAND ${PROJECT_SOURCE_DIR}/tests/install/install_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 300)
endif()
add_subdirectory(vision)
add_subdirectory(record)
add_subdirectory(sim/plant)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_subdirectory(fuzz)
endif()
add_subdirectory(fusion/supervisor)
add_subdirectory(fusion)
add_subdirectory(fusion/visual)
add_subdirectory(experiments)
add_subdirectory(tools/plot)
