# Acceptance tests of the experiment graphs (graphs/seed_*.yaml) under the simulated clock.
add_library(vtp_experiment_run STATIC experiment_run.cpp)
target_include_directories(vtp_experiment_run PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vtp_experiment_run PUBLIC vtp::stages PRIVATE vtp_build_flags)
vtp_add_test(NAME optical_cup_test SOURCES optical_cup_test.cpp LIBS vtp_experiment_run)
vtp_add_test(NAME grasp_vision_touch_test SOURCES grasp_vision_touch_test.cpp LIBS vtp_experiment_run)
vtp_add_test(NAME exploration_test SOURCES exploration_test.cpp LIBS vtp_experiment_run)
vtp_add_test(NAME manipulation_test SOURCES manipulation_test.cpp LIBS vtp_experiment_run)
vtp_add_test(NAME prism_align_test SOURCES prism_align_test.cpp LIBS vtp_experiment_run)
