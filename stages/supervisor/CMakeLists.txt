# vtp::supervisor: the grasp supervisor (phase machine of the grasping, framework and
# optical papers) and its GraspSupervisor stage.
vtp_add_library(NAME supervisor
  SOURCES grasp_phase_machine.cpp grasp_supervisor.cpp
  PUBLIC_LIBS vtp::pipeline vtp::tactile vtp::fusion Eigen3::Eigen
  HEADERS_OF vision)
