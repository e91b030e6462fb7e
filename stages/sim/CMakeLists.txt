# vtp::sim: TactileSim (the tactile array simulator and its non-idealities) and OpticalSim.
vtp_add_library(NAME sim
  SOURCES tactile_sim.cpp tactile_sim_model.cpp tactile_sim_params.cpp tactile_contact_model.cpp
          tactile_motion.cpp tactile_nonidealities.cpp tactile_mismatch.cpp
          lab_calibration_session.cpp optical_sim.cpp
  PUBLIC_LIBS vtp::pipeline vtp::tactile)
