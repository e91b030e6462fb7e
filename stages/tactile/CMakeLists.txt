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
    calibration_fit.cpp
    calibration_fit_file.cpp
    calibration_fit_csv.cpp
    calibration_response_table.cpp
    calibration_response_curve.cpp
    piecewise_linear.cpp
    crosstalk.cpp
    crosstalk_lu.cpp
    crosstalk_substitution.cpp
    crosstalk_matrix.cpp
    calibration_file.cpp
    calibration_core.cpp
    calibration_drift.cpp
    taxel_calibration.cpp
    # contact features and shear/slip (add sources here)
    contact_blob.cpp
    contact_segmenter.cpp
    contact_noise.cpp
    contact_window.cpp
    contact_shape_fit.cpp
    contact_features.cpp
    slip_velocity.cpp
    slip_significance.cpp
    slip_onset.cpp
    shear_slip.cpp
    # optical three-axis sensor (add sources here)
    optical_sensor.cpp
    optical_three_axis.cpp
    optical_forces_sink.cpp
    optical_contacts.cpp
  PUBLIC_LIBS vtp::pipeline Eigen3::Eigen
  PRIVATE_LIBS ${VTP_SPQR} ${VTP_CHOLMOD} ${VTP_SUITESPARSECONFIG})
target_include_directories(vtp_tactile SYSTEM PRIVATE ${VTP_SUITESPARSE_INCLUDE})
