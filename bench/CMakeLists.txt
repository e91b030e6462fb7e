vtp_add_bench(NAME ring_bench SOURCES ring_bench.cpp LIBS vtp::pipeline Boost::headers)
vtp_add_bench(NAME runtime_bench SOURCES runtime_bench.cpp LIBS vtp::pipeline)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
vtp_add_bench(NAME tactile_bench SOURCES tactile_bench.cpp LIBS vtp::stages ${OpenCV_LIBS})
find_library(VTP_APRILTAG_BENCH apriltag REQUIRED)
vtp_add_bench(NAME vision_bench SOURCES vision_bench.cpp LIBS vtp::stages ${VTP_APRILTAG_BENCH})
vtp_add_bench(NAME dds_bench SOURCES dds_bench.cpp LIBS vtp::dds vtp::schemas)

# `make bench` runs every benchmark binary registered above.
get_property(vtp_benchmarks GLOBAL PROPERTY VTP_BENCHMARKS)
set(vtp_bench_commands)
foreach(b IN LISTS vtp_benchmarks)
  list(APPEND vtp_bench_commands COMMAND $<TARGET_FILE:${b}>)
endforeach()
add_custom_target(run_benchmarks ${vtp_bench_commands} DEPENDS ${vtp_benchmarks}
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} USES_TERMINAL)
vtp_add_bench(NAME record_bench SOURCES record_bench.cpp LIBS vtp::stages)
