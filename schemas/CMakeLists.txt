# vtp::schemas: the protobuf messages that leave the process (DDS, log files).
set(vtp_protos ${CMAKE_CURRENT_SOURCE_DIR}/vtp/header.proto)
add_library(vtp_schemas ${vtp_protos})
add_library(vtp::schemas ALIAS vtp_schemas)
set_target_properties(vtp_schemas PROPERTIES EXPORT_NAME schemas)
protobuf_generate(TARGET vtp_schemas LANGUAGE cpp IMPORT_DIRS ${PROJECT_SOURCE_DIR}/schemas
                  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/schemas)
target_include_directories(vtp_schemas PUBLIC
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/schemas> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/vtpipe/schemas> $<INSTALL_INTERFACE:include/vtpipe>)
target_link_libraries(vtp_schemas PUBLIC protobuf::libprotobuf vtp::pipeline)
install(FILES header_convert.h DESTINATION include/vtpipe/schemas)
set_property(GLOBAL APPEND PROPERTY VTP_EXPORTED_TARGETS vtp_schemas)
install(DIRECTORY ${PROJECT_BINARY_DIR}/schemas/vtp DESTINATION include/vtpipe/schemas
        FILES_MATCHING PATTERN "*.pb.h")
install(FILES ${vtp_protos} DESTINATION share/vtpipe/schemas/vtp)
