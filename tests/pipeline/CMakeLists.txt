# Concurrency tests carry the label "concurrency": .ci/run runs them again under TSan.
vtp_add_test(NAME ring_buffer_test SOURCES ring_buffer_test.cpp LIBS vtp::pipeline
             LABELS concurrency)
vtp_add_test(NAME ring_batch_test SOURCES ring_batch_test.cpp LIBS vtp::pipeline
             LABELS concurrency)
vtp_add_test(NAME event_count_test SOURCES event_count_test.cpp LIBS vtp::pipeline
             LABELS concurrency)
vtp_add_test(NAME graph_loader_test SOURCES graph_loader_test.cpp LIBS vtp::stages)
# The publish: and record: sections come from their stage libraries.
vtp_add_test(NAME graph_outputs_test SOURCES graph_outputs_test.cpp LIBS vtp::stages)
vtp_add_test(NAME executor_test SOURCES executor_test.cpp LIBS vtp::stages
             LABELS concurrency)
vtp_add_test(NAME metrics_test SOURCES metrics_test.cpp LIBS vtp::pipeline)
vtp_add_test(NAME pooled_message_test SOURCES pooled_message_test.cpp LIBS vtp::pipeline
             LABELS concurrency)
vtp_add_test(NAME clock_test SOURCES clock_test.cpp LIBS vtp::pipeline LABELS concurrency)
vtp_add_test(NAME stats_report_test SOURCES stats_report_test.cpp
             LIBS vtp::pipeline nlohmann_json::nlohmann_json)
vtp_add_test(NAME cli_test SOURCES cli_test.cpp LIBS vtp::stages nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>")
add_dependencies(cli_test vtpipe)
# libstdc++ 12's <regex> trips -Wmaybe-uninitialized inside std::function under
# -fsanitize=address at -O2 (a false positive in the library header, not in this test).
target_compile_options(cli_test PRIVATE -Wno-maybe-uninitialized)
# Every graph in graphs/ runs (1 s, simulated clock) and feeds every one of its stages.
add_test(NAME graphs_run COMMAND ${PROJECT_SOURCE_DIR}/tests/pipeline/graphs_run_test.sh
                                 $<TARGET_FILE:vtpipe> ${PROJECT_SOURCE_DIR})
set_tests_properties(graphs_run PROPERTIES TIMEOUT 300)
# The script's stats check on made-up stats: an idle `publish:vtp/twist` or `record` fails.
add_test(NAME graphs_run_self_test
         COMMAND ${PROJECT_SOURCE_DIR}/tests/pipeline/graphs_run_test.sh --self-test)
# priority (SCHED_FIFO) and lock_memory per group; the refusals run in death-test children.
vtp_add_test(NAME realtime_test SOURCES realtime_test.cpp LIBS vtp::stages)
vtp_add_test(NAME device_clock_sync_test SOURCES device_clock_sync_test.cpp LIBS vtp::pipeline)
# `vtpipe calibrate --lab-session [--response-table]` against the library's fit.
vtp_add_test(NAME cli_calibrate_lab_test SOURCES cli_calibrate_lab_test.cpp LIBS vtp::stages)
target_compile_definitions(cli_calibrate_lab_test PRIVATE VTPIPE_BINARY="$<TARGET_FILE:vtpipe>")
add_dependencies(cli_calibrate_lab_test vtpipe)
