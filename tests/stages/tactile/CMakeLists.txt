vtp_add_test(NAME tactile_sim_test SOURCES tactile_sim_test.cpp LIBS vtp::stages)
vtp_add_test(NAME frame_sink_test SOURCES frame_sink_test.cpp LIBS vtp::stages)
vtp_add_test(NAME optical_three_axis_test SOURCES optical_three_axis_test.cpp LIBS vtp::stages)
vtp_add_test(NAME optical_sim_test SOURCES optical_sim_test.cpp LIBS vtp::stages)
vtp_add_test(NAME contact_features_test SOURCES contact_features_test.cpp LIBS vtp::stages)
vtp_add_test(NAME contact_shape_fit_test SOURCES contact_shape_fit_test.cpp LIBS vtp::stages)
vtp_add_test(NAME shear_slip_test SOURCES shear_slip_test.cpp LIBS vtp::stages)
vtp_add_test(NAME slip_significance_test SOURCES slip_significance_test.cpp LIBS vtp::stages)
vtp_add_test(NAME slip_onset_test SOURCES slip_onset_test.cpp LIBS vtp::stages)
vtp_add_test(NAME piecewise_linear_test SOURCES piecewise_linear_test.cpp LIBS vtp::stages)
vtp_add_test(NAME calibration_file_test SOURCES calibration_file_test.cpp LIBS vtp::stages)
vtp_add_test(NAME crosstalk_test SOURCES crosstalk_test.cpp LIBS vtp::stages)
vtp_add_test(NAME taxel_calibration_test SOURCES taxel_calibration_test.cpp LIBS vtp::stages)
vtp_add_test(NAME tactile_sim_contact_test SOURCES tactile_sim_contact_test.cpp LIBS vtp::stages)
vtp_add_test(NAME tactile_sim_motion_test SOURCES tactile_sim_motion_test.cpp LIBS vtp::stages)
vtp_add_test(NAME tactile_sim_nonideal_test SOURCES tactile_sim_nonideal_test.cpp LIBS vtp::stages)
vtp_add_test(NAME calibration_fit_test SOURCES calibration_fit_test.cpp LIBS vtp::stages)
vtp_add_test(NAME calibration_fit_monotone_test SOURCES calibration_fit_monotone_test.cpp
  LIBS vtp::stages)
vtp_add_test(NAME contact_sink_test SOURCES contact_sink_test.cpp LIBS vtp::stages)
vtp_add_test(NAME tactile_accuracy_test SOURCES tactile_accuracy_test.cpp LIBS vtp::stages)
vtp_add_test(NAME tactile_graph_test SOURCES tactile_graph_test.cpp LIBS vtp::stages)
vtp_add_test(NAME tactile_sim_mismatch_test SOURCES tactile_sim_mismatch_test.cpp LIBS vtp::stages)
# The accuracy sweep's machinery (tests/testing/tactile_sweep.h), compiled once for the
# tests below that measure with it.
add_library(vtp_tactile_sweep STATIC ../../testing/tactile_sweep.cpp
            ../../testing/tactile_sweep_measure.cpp)
target_include_directories(vtp_tactile_sweep PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vtp_tactile_sweep PUBLIC vtp::stages PRIVATE vtp_build_flags)
# The reduced tactile accuracy sweep (bench/accuracy_sweep runs the full one).
vtp_add_test(NAME accuracy_sweep_test SOURCES accuracy_sweep_test.cpp LIBS vtp_tactile_sweep)
# How slow a slip the frames can show within 5 ms (the sweep's chain and sensors).
vtp_add_test(NAME slip_detection_limit_test SOURCES slip_detection_limit_test.cpp
  LIBS vtp_tactile_sweep)
# ShearSlip's noise-scaled slip test against the dr rule on the sweep's slip trials.
vtp_add_test(NAME slip_noise_sweep_test SOURCES slip_noise_sweep_test.cpp LIBS vtp_tactile_sweep)
# False slips in the sweep's 60 s hold at other positions and start times.
vtp_add_test(NAME slip_hold_placements_test SOURCES slip_hold_placements_test.cpp
  LIBS vtp_tactile_sweep)
# The onset-aware slip test against the windows on the sweep's slip trials.
vtp_add_test(NAME slip_onset_sweep_test SOURCES slip_onset_sweep_test.cpp LIBS vtp_tactile_sweep)
# What bounds the force of small contacts near the array's corner (the sweep's chain).
vtp_add_test(NAME small_contact_force_test SOURCES small_contact_force_test.cpp
  LIBS vtp_tactile_sweep)
# What bounds the centroid and force of the sweep's largest contacts (the sweep's chain).
vtp_add_test(NAME large_contact_test SOURCES large_contact_test.cpp LIBS vtp_tactile_sweep)
# What bounds the orientation of the sweep's widest lines (the sweep's chain).
vtp_add_test(NAME wide_line_orientation_test SOURCES wide_line_orientation_test.cpp
  LIBS vtp_tactile_sweep)
# Which of the lab preset's non-idealities bounds the onset test's worst 5 mm/s step.
vtp_add_test(NAME slip_onset_effect_test SOURCES slip_onset_effect_test.cpp LIBS vtp_tactile_sweep)
