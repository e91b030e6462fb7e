# vtp::fusion: the control side's servo laws and fusion (Eigen only: no OpenCV, no DDS).
vtp_add_library(NAME fusion
  SOURCES
    fusion_params.cpp
    feature_pid.cpp
    tactile_servo_law.cpp
    tactile_servo.cpp
    twist_fusion.cpp
    twist_fusion_stage.cpp
  PUBLIC_LIBS vtp::pipeline Eigen3::Eigen
  HEADERS_OF tactile vision)
