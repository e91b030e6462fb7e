# vtp::view_stages: the View stage and the `view:` section (the live view), and the
# conversions of the payloads to Foxglove's well-known messages (schemas/foxglove) it
# draws with: images, image annotations, frame transforms.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

vtp_add_library(NAME view_stages
  SOURCES foxglove_convert.cpp foxglove_annotations.cpp view.cpp view_streams.cpp
          view_visual_streams.cpp view_section.cpp
  PUBLIC_LIBS vtp::view vtp::wire vtp::record vtp::schemas vtp::vision vtp::ssd vtp::fusion vtp::tactile
              vtp::pipeline Eigen3::Eigen opencv_core opencv_imgcodecs)
