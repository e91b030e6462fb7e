vtp_add_test(NAME log_format_test SOURCES log_format_test.cpp LIBS vtp::record vtp::schemas)
vtp_add_test(NAME record_stages_test SOURCES record_stages_test.cpp LIBS vtp::stages
             LABELS concurrency)
vtp_add_test(NAME log_cli_test SOURCES log_cli_test.cpp
             LIBS vtp::stages nlohmann_json::nlohmann_json)
target_compile_definitions(log_cli_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>")
add_dependencies(log_cli_test vtpipe)
# Not under TSan: its seed-graph run publishes over Fast DDS, which TSan misreads (see
# tests/dds/CMakeLists.txt); its faults are of files and processes, not of the runtime.
vtp_add_test(NAME record_faults_test SOURCES record_faults_test.cpp
             LIBS vtp::stages nlohmann_json::nlohmann_json)
target_compile_definitions(record_faults_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>"
                                                      VTP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(record_faults_test vtpipe)
