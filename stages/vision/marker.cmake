# vtp::marker: marker detection (OpenCV aruco or libapriltag), corner refinement, pose
# (IPPE + continuity + joint LM), tracking mode, the MarkerPose stage. Included from
# stages/CMakeLists.txt; paths are relative to stages/.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_path(VTP_APRILTAG_INCLUDE apriltag/apriltag.h REQUIRED)
find_library(VTP_APRILTAG apriltag REQUIRED)

vtp_add_library(NAME marker
  SOURCES
    vision/marker_dictionary.cpp
    vision/marker_corner_refiner.cpp
    vision/marker_detector.cpp
    vision/marker_pose_estimator.cpp
    vision/marker_tracker.cpp
    vision/marker_pose.cpp
    vision/marker_pose_sink.cpp
  PUBLIC_LIBS vtp::vision vtp::pipeline Eigen3::Eigen opencv_core opencv_imgproc opencv_calib3d opencv_aruco
  PRIVATE_LIBS ${VTP_APRILTAG})
target_include_directories(vtp_marker SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS}
                           PRIVATE ${VTP_APRILTAG_INCLUDE})
