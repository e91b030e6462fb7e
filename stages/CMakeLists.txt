# One library per stage area, then vtp::stages: the built-in catalog over all of them.
add_library(vtp_tactile INTERFACE)
add_library(vtp::tactile ALIAS vtp_tactile)
set_target_properties(vtp_tactile PROPERTIES EXPORT_NAME tactile)
target_include_directories(vtp_tactile INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/vtpipe>)
target_link_libraries(vtp_tactile INTERFACE vtp::pipeline)
set_property(GLOBAL APPEND PROPERTY VTP_EXPORTED_TARGETS vtp_tactile)

vtp_add_library(NAME sim SOURCES sim/tactile_sim.cpp PUBLIC_LIBS vtp::pipeline vtp::tactile)
vtp_add_library(NAME io SOURCES io/frame_sink.cpp PUBLIC_LIBS vtp::pipeline vtp::tactile)
vtp_add_library(NAME stages SOURCES builtin_catalog.cpp PUBLIC_LIBS vtp::sim vtp::io)
