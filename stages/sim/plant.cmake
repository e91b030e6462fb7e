# vtp::plant_sim: the closed-loop plant (PlantModel, PlantSim) over the tactile simulator.
vtp_add_library(NAME plant_sim
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/plant_params.cpp
                        ${CMAKE_CURRENT_LIST_DIR}/plant_model.cpp
                        ${CMAKE_CURRENT_LIST_DIR}/prism_contact.cpp
                        ${CMAKE_CURRENT_LIST_DIR}/convex_polygon.cpp
                        ${CMAKE_CURRENT_LIST_DIR}/plant_command.cpp
                        ${CMAKE_CURRENT_LIST_DIR}/plant_sim.cpp
                        ${CMAKE_CURRENT_LIST_DIR}/tool_script.cpp
                        ${CMAKE_CURRENT_LIST_DIR}/servo_float.cpp
                        ${CMAKE_CURRENT_LIST_DIR}/plant_optical.cpp
                PUBLIC_LIBS vtp::sim vtp::pipeline vtp::tactile Eigen3::Eigen)
