# vtp::plant_sim: the closed-loop plant (PlantModel, PlantSim) over the tactile simulator.
vtp_add_library(NAME plant_sim
  SOURCES plant_params.cpp plant_model.cpp prism_contact.cpp convex_polygon.cpp plant_command.cpp
          plant_sim.cpp tool_script.cpp servo_float.cpp plant_optical.cpp
  PUBLIC_LIBS vtp::sim vtp::pipeline vtp::tactile Eigen3::Eigen
  HEADERS_OF supervisor fusion vision)
