# vtp::schemas: the protobuf messages that leave the process (DDS, log files).
set(vtp_protos ${CMAKE_CURRENT_SOURCE_DIR}/vtp/header.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/vtp/geometry.proto ${CMAKE_CURRENT_SOURCE_DIR}/vtp/tactile.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/vtp/vision.proto ${CMAKE_CURRENT_SOURCE_DIR}/vtp/fusion.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/vtp/stats.proto)
# In-process type <-> protobuf conversions (compiled with the project's warnings).
set(vtp_schema_converters convert_checks.cpp tactile_convert.cpp vision_convert.cpp
  fusion_convert.cpp stats_convert.cpp)
# The grasp supervisor's GripperCommand and PhaseEvent.
list(APPEND vtp_protos ${CMAKE_CURRENT_SOURCE_DIR}/vtp/grasp.proto)
list(APPEND vtp_schema_converters grasp_convert.cpp)
add_library(vtp_schemas ${vtp_protos} ${vtp_schema_converters})
add_library(vtp::schemas ALIAS vtp_schemas)
set_target_properties(vtp_schemas PROPERTIES EXPORT_NAME schemas)
protobuf_generate(TARGET vtp_schemas LANGUAGE cpp IMPORT_DIRS ${PROJECT_SOURCE_DIR}/schemas
                  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/schemas)
target_include_directories(vtp_schemas PUBLIC
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/schemas> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/vtpipe/schemas> $<INSTALL_INTERFACE:include/vtpipe>)
target_link_libraries(vtp_schemas PUBLIC protobuf::libprotobuf vtp::pipeline Eigen3::Eigen
                      PRIVATE $<BUILD_INTERFACE:vtp_build_flags>)
install(FILES header_convert.h convert_checks.h tactile_convert.h vision_convert.h
        fusion_convert.h stats_convert.h DESTINATION include/vtpipe/schemas)
install(FILES grasp_convert.h DESTINATION include/vtpipe/schemas)
set_property(GLOBAL APPEND PROPERTY VTP_EXPORTED_TARGETS vtp_schemas)
install(DIRECTORY ${PROJECT_BINARY_DIR}/schemas/vtp DESTINATION include/vtpipe/schemas
        FILES_MATCHING PATTERN "*.pb.h")
install(FILES ${vtp_protos} DESTINATION share/vtpipe/schemas/vtp)
