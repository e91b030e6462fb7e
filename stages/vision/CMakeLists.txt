# vtp::vision: camera sources, camera model, pooled images, and the vision payload types
# (vision_types.h, servo_types.h) that the fusion side reads.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d videoio imgcodecs aruco)

vtp_add_library(NAME vision
  SOURCES
    # camera sources (add sources here)
    image_pool.cpp
    camera_model.cpp
    ros_camera_info.cpp
    aruco_dictionary.cpp
    video_source.cpp
  PUBLIC_LIBS vtp::pipeline Eigen3::Eigen ${OpenCV_LIBS})
