# vtp::tactile: taxel calibration, contact features, shear/slip, the optical sensor.
# SuiteSparse from Debian has no CMake package: CHOLMOD and SPQR are found directly.
find_path(VTP_SUITESPARSE_INCLUDE cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(VTP_CHOLMOD cholmod REQUIRED)
find_library(VTP_SPQR spqr REQUIRED)
find_library(VTP_SUITESPARSECONFIG suitesparseconfig REQUIRED)

vtp_add_library(NAME tactile
  SOURCES
    tactile_types.cpp
    # taxel calibration (add sources here)
    # contact features and shear/slip (add sources here)
    # optical three-axis sensor (add sources here)
  PUBLIC_LIBS vtp::pipeline Eigen3::Eigen
  PRIVATE_LIBS ${VTP_SPQR} ${VTP_CHOLMOD} ${VTP_SUITESPARSECONFIG})
target_include_directories(vtp_tactile SYSTEM PRIVATE ${VTP_SUITESPARSE_INCLUDE})
