# vtp::supervisor: the grasp supervisor (phase machine of the grasping, framework and
# optical papers) and its GraspSupervisor stage. Included from stages/CMakeLists.txt;
# paths are relative to stages/.
vtp_add_library(NAME supervisor
  SOURCES fusion/grasp_phase_machine.cpp fusion/grasp_supervisor.cpp
  PUBLIC_LIBS vtp::pipeline vtp::tactile Eigen3::Eigen)
target_link_libraries(vtp_stages PUBLIC vtp::supervisor)
