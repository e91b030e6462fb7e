# vtp::stages: the built-in catalog (builtin_catalog.cpp), the one list of every stage kind.
vtp_add_library(NAME stages SOURCES builtin_catalog.cpp
  PUBLIC_LIBS vtp::tactile vtp::sim vtp::io vtp::serial vtp::vision vtp::fusion vtp::marker vtp::ssd
              vtp::supervisor vtp::fusion_visual vtp::image_servo vtp::plant_sim
              vtp::vision_sim vtp::record_stages vtp::dds_stages vtp::view_stages)
