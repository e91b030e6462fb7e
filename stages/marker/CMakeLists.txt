# vtp::marker: marker detection (OpenCV aruco or libapriltag), corner refinement, pose
# (IPPE + continuity + joint LM), tracking mode, the MarkerPose stage.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_path(VTP_APRILTAG_INCLUDE apriltag/apriltag.h REQUIRED)
find_library(VTP_APRILTAG apriltag REQUIRED)

vtp_add_library(NAME marker
  SOURCES marker_dictionary.cpp apriltag_family_from_aruco.cpp marker_corner_refiner.cpp marker_detector.cpp
          marker_pose_estimator.cpp marker_tracker.cpp marker_pose.cpp marker_pose_sink.cpp
  PUBLIC_LIBS vtp::vision vtp::pipeline Eigen3::Eigen opencv_core opencv_imgproc opencv_calib3d
              opencv_aruco
  PRIVATE_LIBS ${VTP_APRILTAG})
target_include_directories(vtp_marker SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS}
                           PRIVATE ${VTP_APRILTAG_INCLUDE})
