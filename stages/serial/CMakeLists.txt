# vtp::serial: SerialTactile's pieces (for now: the device-clock estimator).
vtp_add_library(NAME serial SOURCES clock_sync.cpp PUBLIC_LIBS vtp::pipeline)
