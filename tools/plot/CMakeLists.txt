# vtp_plot: `vtpipe plot`'s figures from a .vtlog, drawn with OpenCV (docs/plot.md). An
# offline tool over the record reader and the wire registry, so it lives outside the
# runtime (pipeline/ has no OpenCV); only the CLI and its tests link it (not installed).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(vtp_plot STATIC ticks.cpp axes.cpp phase_bands.cpp log_data.cpp time_figures.cpp
            cloud_figure.cpp plot_log.cpp)
target_include_directories(vtp_plot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vtp_plot PUBLIC vtp::wire vtp::record opencv_core opencv_imgproc
                      opencv_imgcodecs PRIVATE vtp_build_flags)
