# vtp::image_servo: the image-based visual servo (ImageServo) over the camera model.
vtp_add_library(NAME image_servo
  SOURCES image_servo_law.cpp image_servo.cpp
  PUBLIC_LIBS vtp::pipeline vtp::vision Eigen3::Eigen
  HEADERS_OF fusion)
