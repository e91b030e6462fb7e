# vtp::fusion_visual: VisualServo and PointCloud (issue 6), Eigen only. Included from
# stages/CMakeLists.txt; paths are relative to stages/.
vtp_add_library(NAME fusion_visual
  SOURCES
    fusion/visual_servo_law.cpp
    fusion/point_cloud_fit.cpp
    fusion/visual_params.cpp
    fusion/visual_servo.cpp
    fusion/point_cloud.cpp
  PUBLIC_LIBS vtp::pipeline Eigen3::Eigen)
target_link_libraries(vtp_stages PUBLIC vtp::fusion_visual)
