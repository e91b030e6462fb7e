# One library per stage area, then vtp::stages: the built-in catalog over all of them.
add_subdirectory(tactile)

vtp_add_library(NAME sim SOURCES sim/tactile_sim.cpp PUBLIC_LIBS vtp::pipeline vtp::tactile)
vtp_add_library(NAME io SOURCES io/frame_sink.cpp PUBLIC_LIBS vtp::pipeline vtp::tactile)
vtp_add_library(NAME stages SOURCES builtin_catalog.cpp PUBLIC_LIBS vtp::sim vtp::io)
