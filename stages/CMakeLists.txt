# One library per stage area, then vtp::stages: the built-in catalog over all of them.
add_subdirectory(tactile)

vtp_add_library(NAME sim SOURCES sim/tactile_sim.cpp sim/tactile_sim_model.cpp sim/tactile_sim_params.cpp sim/tactile_contact_model.cpp sim/tactile_motion.cpp sim/tactile_nonidealities.cpp sim/optical_sim.cpp PUBLIC_LIBS vtp::pipeline vtp::tactile)
vtp_add_library(NAME io SOURCES io/frame_sink.cpp io/contact_sink.cpp PUBLIC_LIBS vtp::pipeline vtp::tactile)
# vtp::wire: the wire-type registry (in-process payloads <-> protobuf bytes).
vtp_add_library(NAME wire SOURCES io/wire_type.cpp io/wire_types.cpp PUBLIC_LIBS vtp::pipeline vtp::schemas)
vtp_add_library(NAME stages SOURCES builtin_catalog.cpp PUBLIC_LIBS vtp::sim vtp::io)
vtp_add_library(NAME ros2_out SOURCES io/ros2_mapping.cpp io/ros2_publisher.cpp PUBLIC_LIBS vtp::dds_ros2 vtp::pipeline Eigen3::Eigen)
vtp_add_library(NAME dds_stages SOURCES io/dds_endpoint.cpp io/dds_publish.cpp io/dds_subscribe.cpp PUBLIC_LIBS vtp::pipeline vtp::dds vtp::wire vtp::ros2_out)
target_link_libraries(vtp_stages PUBLIC vtp::dds_stages)
