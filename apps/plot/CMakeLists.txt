# vtp::plot: `vtpipe plot`'s figures from a .vtlog, drawn with OpenCV (docs/plot.md). An
# offline tool over the record reader and the wire registry; only the command and its
# tests link it (not installed).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
vtp_add_library(NAME plot NOT_INSTALLED
  SOURCES ticks.cpp axes.cpp phase_bands.cpp log_data.cpp time_figures.cpp cloud_figure.cpp
          plot_log.cpp
  PUBLIC_LIBS vtp::wire vtp::record opencv_core opencv_imgproc opencv_imgcodecs
  HEADERS_OF fusion)
