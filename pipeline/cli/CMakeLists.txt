find_package(CLI11 REQUIRED)
add_executable(vtpipe main.cpp run_command.cpp calibrate_command.cpp stages_command.cpp)
target_link_libraries(vtpipe PRIVATE vtp_build_flags vtp::stages CLI11::CLI11)
install(TARGETS vtpipe RUNTIME DESTINATION bin)
