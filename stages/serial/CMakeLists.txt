# vtp::serial: SerialTactile, the serial port and the protocol decoders of tactile devices.
vtp_add_library(NAME serial
  SOURCES
    serial_port.cpp
    csv_decoder.cpp
    decoder_factory.cpp
    serial_tactile.cpp
  PUBLIC_LIBS vtp::pipeline vtp::tactile)
