# vtp::dds_stages: DdsPublish and DdsSubscribe over the wire-type registry, and the ROS 2
# mapping of the payloads to geometry_msgs (ros2_mapping, ros2_publisher).
vtp_add_library(NAME dds_stages
  SOURCES dds_endpoint.cpp dds_publish.cpp dds_subscribe.cpp discovery_section.cpp
          publish_section.cpp ros2_mapping.cpp ros2_publisher.cpp security_section.cpp
  PUBLIC_LIBS vtp::pipeline vtp::dds vtp::dds_ros2 vtp::wire Eigen3::Eigen
  HEADERS_OF fusion tactile vision)
