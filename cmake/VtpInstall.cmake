# install(): headers, libraries and an exported CMake package, so that another
# application can find_package(vtpipe) and link vtp::pipeline, vtp::stages, ...
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(vtp_exported GLOBAL PROPERTY VTP_EXPORTED_TARGETS)
install(TARGETS ${vtp_exported} EXPORT vtpipeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION include/vtpipe)
install(DIRECTORY pipeline record dds view wire stages DESTINATION include/vtpipe
        FILES_MATCHING PATTERN "*.h")
install(EXPORT vtpipeTargets NAMESPACE vtp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vtpipe)
configure_package_config_file(cmake/vtpipeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/vtpipeConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vtpipe)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vtpipeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vtpipeConfig.cmake ${PROJECT_BINARY_DIR}/vtpipeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vtpipe)
install(DIRECTORY graphs DESTINATION share/vtpipe)
