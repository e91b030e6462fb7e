# The `vtpipe` command: run, validate, stages, calibrate, echo, topics, log, markers, track, plot,
# security.
find_package(CLI11 REQUIRED)
add_executable(vtpipe main.cpp run_command.cpp calibrate_command.cpp stages_command.cpp
               markers_command.cpp log_command.cpp dds_commands.cpp track_command.cpp
               plot_command.cpp live_view.cpp view_command.cpp security_command.cpp
               pki_documents.cpp discovery_server_command.cpp)
target_link_libraries(vtpipe PRIVATE vtp_build_flags vtp::stages vtp::plot CLI11::CLI11
                      nlohmann_json::nlohmann_json opencv_imgcodecs)
vtp_include_root(vtpipe apps/vtpipe vtpipe_root)
target_include_directories(vtpipe PRIVATE ${vtpipe_root})
install(TARGETS vtpipe RUNTIME DESTINATION bin)
