vtp_add_bench(NAME ring_bench SOURCES ring_bench.cpp LIBS vtp::pipeline Boost::headers)
vtp_add_bench(NAME runtime_bench SOURCES runtime_bench.cpp LIBS vtp::pipeline)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
vtp_add_bench(NAME tactile_bench SOURCES tactile_bench.cpp LIBS vtp::stages ${OpenCV_LIBS})
find_library(VTP_APRILTAG_BENCH apriltag REQUIRED)
vtp_add_bench(NAME vision_bench
  SOURCES vision_bench.cpp vision_bench_recall.cpp ../tests/testing/marker_conditions.cpp LIBS vtp::stages ${VTP_APRILTAG_BENCH})
# The vision accuracy sweep (errors against CameraSim's truth, not timings).
vtp_add_bench(NAME accuracy_sweep_vision
  SOURCES accuracy_sweep_vision.cpp ../tests/testing/vision_accuracy_sweep.cpp LIBS vtp::stages)
vtp_add_bench(NAME dds_bench SOURCES dds_bench.cpp dds_bench_codec.cpp allocation_count.cpp LIBS vtp::dds_stages vtp::dds vtp::schemas)
vtp_add_bench(NAME record_bench SOURCES record_bench.cpp LIBS vtp::stages)
vtp_add_bench(NAME serial_decode_bench SOURCES serial_decode_bench.cpp allocation_count.cpp
  LIBS vtp::serial)
# SerialTactile end to end over a pty against a bare read() loop (openpty: libutil).
vtp_add_bench(NAME serial_bench SOURCES serial_bench.cpp LIBS vtp::serial util Threads::Threads)

# SSD tracking beside OpenCV's ECC and, only when found, ViSP (optional: benchmark only;
# Debian libvisp-dev, `scripts/setup --bench`).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video)
vtp_add_bench(NAME ssd_bench SOURCES ssd_bench.cpp LIBS vtp::ssd ${OpenCV_LIBS})
# In a function: VISPConfig.cmake sets C++17 and OpenMP flags, which must not leak into
# the other targets of this directory.
function(vtp_add_visp_to_ssd_bench)
  find_package(VISP QUIET)
  if(VISP_FOUND)
    # ViSP 3.5's headers are not valid C++20: its wrapper is compiled as C++17.
    target_sources(ssd_bench PRIVATE ssd_bench_visp.cpp)
    set_source_files_properties(ssd_bench_visp.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
    target_compile_definitions(ssd_bench PRIVATE VTP_HAVE_VISP=1)
    target_link_libraries(ssd_bench PRIVATE ${VISP_LIBRARIES})
  endif()
endfunction()
vtp_add_visp_to_ssd_bench()

# The whole chain (two 1.9 kHz arrays and a camera to the published twist) against the
# same algorithms wired with tbb::flow::graph; only when TBB (Debian libtbb-dev) is found.
find_package(TBB QUIET)
if(TBB_FOUND)
  vtp_add_bench(NAME pipeline_bench
    SOURCES pipeline_bench.cpp pipeline_bench_common.cpp pipeline_bench_inputs.cpp
            pipeline_bench_stages.cpp pipeline_bench_finger.cpp pipeline_bench_direct.cpp
            pipeline_bench_vtpipe.cpp pipeline_bench_tbb.cpp pipeline_bench_scaling.cpp
    LIBS vtp::stages TBB::tbb)
  # Correctness only, no timing: in free-running mode both variants publish the same
  # number of twists per finger and the same last twist (the bench exits 1 otherwise).
  if(VTP_BUILD_TESTS)
    add_test(NAME pipeline_bench_outputs_equal
             COMMAND pipeline_bench --free_frames=5000 --free_rounds=2
                     --benchmark_filter=FreeRunning
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
endif()

# The live view's reader for bench/view_bench.py: a WebSocket client that drains and counts.
add_executable(ws_drain_client view/ws_drain_client.cpp)
target_link_libraries(ws_drain_client PRIVATE vtp_build_flags Boost::headers
                      nlohmann_json::nlohmann_json Threads::Threads)

# vtpipe's server serving a message file, the counterpart of the Node peer server.
add_executable(view_server_peer view/server_peer.cpp)
target_link_libraries(view_server_peer PRIVATE vtp_build_flags vtp::view
                      nlohmann_json::nlohmann_json)
target_include_directories(view_server_peer PRIVATE ${PROJECT_SOURCE_DIR})

# The soak (bench/soak.cpp): the two-finger chain at 2 x 1.9 kHz with DDS and recording,
# 30 min by default, with --view the live view and a ws_drain_client reading it. Not a
# benchmark `make bench` runs; its 60 s version is a test.
add_executable(soak soak.cpp soak_view.cpp)
target_link_libraries(soak PRIVATE vtp_build_flags vtp::stages vtp::dds_stages vtp::dds
                      vtp::view_stages vtp::pipeline nlohmann_json::nlohmann_json)
target_include_directories(soak PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(soak PRIVATE SOAK_DRAIN_CLIENT="$<TARGET_FILE:ws_drain_client>")
add_dependencies(soak ws_drain_client)
if(VTP_BUILD_TESTS)
  add_test(NAME soak_60s
           COMMAND soak --seconds 60 --warmup-seconds 20 --max-rss-slope-kib-per-min 1024 --view)
  set_tests_properties(soak_60s PROPERTIES LABELS "soak;concurrency" TIMEOUT 240 RUN_SERIAL TRUE)
endif()

# What DDS Security costs (bench/dds_security_bench.cpp, docs/security.md); needs a PKI
# from `vtpipe security init DIR --participants pub,sub`, so `make bench` does not run it.
add_executable(dds_security_bench dds_security_bench.cpp)
target_link_libraries(dds_security_bench PRIVATE vtp_build_flags vtp::dds)
target_include_directories(dds_security_bench PRIVATE ${PROJECT_SOURCE_DIR})

# `make bench` runs every benchmark binary registered above.
get_property(vtp_benchmarks GLOBAL PROPERTY VTP_BENCHMARKS)
set(vtp_bench_commands)
foreach(b IN LISTS vtp_benchmarks)
  list(APPEND vtp_bench_commands COMMAND $<TARGET_FILE:${b}>)
endforeach()
# The Python reader against `vtpipe log dump --json` (python/CMakeLists.txt finds VTP_PYTHON3).
list(APPEND vtp_bench_commands COMMAND ${VTP_PYTHON3} bench/python_log_bench.py
     --vtpipe $<TARGET_FILE:vtpipe>)
# The live view's overhead on the paced demo graph and its throughput against the
# official Node server (bench/view_bench.py; Node parts skipped without node_modules).
list(APPEND vtp_bench_commands COMMAND ${VTP_PYTHON3} bench/view_bench.py
     --vtpipe $<TARGET_FILE:vtpipe> --drain-client $<TARGET_FILE:ws_drain_client>
     --server-peer $<TARGET_FILE:view_server_peer>)
add_custom_target(run_benchmarks ${vtp_bench_commands}
                  DEPENDS ${vtp_benchmarks} vtpipe ws_drain_client view_server_peer
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} USES_TERMINAL)

# The tactile accuracy sweep: oracle, fitted and mismatched + fitted calibrations over
# contact sizes, forces, positions, slip speeds and seeds (docs/accuracy.md).
vtp_add_bench(NAME accuracy_sweep
  SOURCES accuracy_sweep.cpp ../tests/testing/tactile_sweep.cpp
          ../tests/testing/tactile_sweep_measure.cpp
  LIBS vtp::stages)
