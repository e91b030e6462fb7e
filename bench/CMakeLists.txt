vtp_add_bench(NAME ring_bench SOURCES ring_bench.cpp LIBS vtp::pipeline Boost::headers)
vtp_add_bench(NAME runtime_bench SOURCES runtime_bench.cpp LIBS vtp::pipeline)

# `make bench` runs every benchmark binary registered above.
get_property(vtp_benchmarks GLOBAL PROPERTY VTP_BENCHMARKS)
set(vtp_bench_commands)
foreach(b IN LISTS vtp_benchmarks)
  list(APPEND vtp_bench_commands COMMAND $<TARGET_FILE:${b}>)
endforeach()
add_custom_target(run_benchmarks ${vtp_bench_commands} DEPENDS ${vtp_benchmarks}
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} USES_TERMINAL)
