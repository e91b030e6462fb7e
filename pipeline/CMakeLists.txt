# vtp::pipeline: the runtime. It links neither OpenCV nor Fast DDS.
vtp_add_library(NAME pipeline
  SOURCES
    catalog.cpp
    clock.cpp
    device_clock_sync.cpp
    param_visitors.cpp
    config_error.cpp
    event_count.cpp
    executor.cpp
    realtime.cpp
    graph.cpp
    graph_config.cpp
    message_pool.cpp
    metrics.cpp
    number_list.cpp
    params.cpp
    stage.cpp
    stats_report.cpp
  PUBLIC_LIBS yaml-cpp Threads::Threads
  # Header-only, used in stats_report.cpp only: not part of the installed interface.
  PRIVATE_LIBS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
