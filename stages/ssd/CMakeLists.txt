# vtp::ssd: the SSD template tracker (warps, pyramids, templates, the SsdTracker stage).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
vtp_add_library(NAME ssd
  SOURCES ssd_warp.cpp ssd_pyramid.cpp ssd_template.cpp ssd_patch_tracker.cpp ssd_patch_spec.cpp
          ssd_tracker.cpp
  PUBLIC_LIBS vtp::pipeline vtp::vision Eigen3::Eigen ${OpenCV_LIBS})
