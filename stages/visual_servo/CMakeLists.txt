# vtp::fusion_visual: VisualServo and PointCloud, Eigen only (no OpenCV).
vtp_add_library(NAME fusion_visual
  SOURCES visual_servo_law.cpp point_cloud_fit.cpp visual_params.cpp visual_servo.cpp
          point_cloud.cpp
  PUBLIC_LIBS vtp::pipeline Eigen3::Eigen
  HEADERS_OF fusion tactile vision)
