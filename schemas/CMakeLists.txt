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
# The remaining in-process payloads: sensor/frame poses, servo status and events, the
# plant, camera and optical simulators' truth, the optical sensor's forces. Their headers
# are plain structs (or stage headers whose structs alone are used): no stage library links.
list(APPEND vtp_protos ${CMAKE_CURRENT_SOURCE_DIR}/vtp/plant.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/vtp/optical.proto)
list(APPEND vtp_schema_converters fusion_payloads_convert.cpp servo_convert.cpp
  camera_truth_convert.cpp optical_convert.cpp plant_convert.cpp)
# Foxglove's well-known schemas (package foxglove, message names foxglove.RawImage, ...)
# for the live view's standard panels; stages/view converts the payloads to them.
set(vtp_foxglove_protos)
foreach(name Point2 Color Vector3 Quaternion KeyValuePair RawImage CompressedImage
        CircleAnnotation PointsAnnotation TextAnnotation ImageAnnotations FrameTransform
        FrameTransforms)
  list(APPEND vtp_foxglove_protos ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/${name}.proto)
endforeach()
list(APPEND vtp_protos ${vtp_foxglove_protos})
vtp_add_library(NAME schemas SOURCES ${vtp_protos} ${vtp_schema_converters}
  PUBLIC_LIBS protobuf::libprotobuf vtp::pipeline Eigen3::Eigen
  HEADERS_OF tactile sim fusion vision supervisor fusion_visual plant_sim vision_sim)
protobuf_generate(TARGET vtp_schemas LANGUAGE cpp IMPORT_DIRS ${PROJECT_SOURCE_DIR}/schemas
                  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/schemas)
target_include_directories(vtp_schemas PUBLIC
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/schemas> $<INSTALL_INTERFACE:include/vtpipe/schemas>)
install(FILES header_convert.h convert_checks.h tactile_convert.h vision_convert.h
        fusion_convert.h stats_convert.h DESTINATION include/vtpipe/schemas)
install(FILES grasp_convert.h DESTINATION include/vtpipe/schemas)
install(FILES vector_convert.h fusion_payloads_convert.h servo_convert.h camera_truth_convert.h
        optical_convert.h plant_convert.h DESTINATION include/vtpipe/schemas)
install(DIRECTORY ${PROJECT_BINARY_DIR}/schemas/vtp DESTINATION include/vtpipe/schemas
        FILES_MATCHING PATTERN "*.pb.h")
install(FILES ${vtp_protos} DESTINATION share/vtpipe/schemas/vtp)
install(DIRECTORY ${PROJECT_BINARY_DIR}/schemas/foxglove DESTINATION include/vtpipe/schemas
        FILES_MATCHING PATTERN "*.pb.h")
install(FILES ${vtp_foxglove_protos} DESTINATION share/vtpipe/schemas/foxglove)
