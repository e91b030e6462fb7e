# vtp::view_stages: the payloads to Foxglove's well-known messages (schemas/foxglove) for
# the live view: images, image annotations, frame transforms.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

vtp_add_library(NAME view_stages
  SOURCES foxglove_convert.cpp foxglove_annotations.cpp
  PUBLIC_LIBS vtp::schemas vtp::vision vtp::fusion vtp::tactile vtp::pipeline Eigen3::Eigen
              opencv_core opencv_imgcodecs)
