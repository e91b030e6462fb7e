# libFuzzer target for the .vtlog reader (clang only; `make fuzz` builds and runs it).
set(vtlog_fuzz_sources ${PROJECT_SOURCE_DIR}/record/crc32c.cpp
                       ${PROJECT_SOURCE_DIR}/record/log_reader.cpp)
add_executable(vtlog_reader_fuzz vtlog_reader_fuzz.cpp ${vtlog_fuzz_sources})
target_include_directories(vtlog_reader_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(vtlog_reader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -g -O1
                                                 -Wall -Wextra -Werror)
target_link_options(vtlog_reader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
add_executable(vtlog_fuzz_seeds vtlog_fuzz_seeds.cpp
               ${PROJECT_SOURCE_DIR}/record/crc32c.cpp
               ${PROJECT_SOURCE_DIR}/record/log_writer.cpp)
target_include_directories(vtlog_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})

# libFuzzer target for graph and calibration files: the parsers' own sources, built with
# the fuzzer's instrumentation so it is guided by their branches.
# SuiteSparse as stages/tactile found it (VTP_SUITESPARSE_INCLUDE, VTP_CHOLMOD, ...).
set(config_fuzz_sources
    ${PROJECT_SOURCE_DIR}/pipeline/config_error.cpp
    ${PROJECT_SOURCE_DIR}/pipeline/event_count.cpp
    ${PROJECT_SOURCE_DIR}/pipeline/graph_config.cpp
    ${PROJECT_SOURCE_DIR}/pipeline/param_visitors.cpp
    ${PROJECT_SOURCE_DIR}/stages/dds/publish_section.cpp
    ${PROJECT_SOURCE_DIR}/stages/record/record_section.cpp
    ${PROJECT_SOURCE_DIR}/stages/tactile/calibration_core.cpp
    ${PROJECT_SOURCE_DIR}/stages/tactile/calibration_drift.cpp
    ${PROJECT_SOURCE_DIR}/stages/tactile/calibration_file.cpp
    ${PROJECT_SOURCE_DIR}/stages/tactile/piecewise_linear.cpp
    ${PROJECT_SOURCE_DIR}/stages/tactile/crosstalk.cpp
    ${PROJECT_SOURCE_DIR}/stages/tactile/crosstalk_lu.cpp
    ${PROJECT_SOURCE_DIR}/stages/tactile/crosstalk_matrix.cpp
    ${PROJECT_SOURCE_DIR}/stages/tactile/crosstalk_substitution.cpp)
add_executable(config_fuzz config_fuzz.cpp ${config_fuzz_sources})
target_include_directories(config_fuzz PRIVATE ${PROJECT_SOURCE_DIR} ${VTP_SUITESPARSE_INCLUDE})
target_compile_options(config_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -g -O1
                                           -Wall -Wextra -Werror)
target_link_options(config_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(config_fuzz PRIVATE yaml-cpp Eigen3::Eigen ${VTP_CHOLMOD}
                                          ${VTP_SUITESPARSECONFIG})
