# vtp::dds_ros2: the standard ROS 2 geometry_msgs types (TwistStamped, PoseStamped,
# WrenchStamped) as Fast DDS types with ROS 2 names and XCDR1 layout, and their writer.
vtp_add_library(NAME dds_ros2
  SOURCES
    geometry_msgs_cdr.cpp
    ros2_writer.cpp
  PUBLIC_LIBS vtp::dds)
