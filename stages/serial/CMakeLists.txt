# vtp::serial: SerialTactile, the serial port, the wire-protocol decoders of tactile
# devices (frame_decoder.h) and the device-clock estimator. vtp::record for its CRC-32C
# (record/ sits below stages/ in the layers).
vtp_add_library(NAME serial
  SOURCES
    serial_port.cpp
    csv_decoder.cpp
    dsacon32m_decoder.cpp
    framed_decoder.cpp
    crc.cpp
    decoder_factory.cpp
    serial_tactile.cpp
  PUBLIC_LIBS vtp::pipeline vtp::tactile PRIVATE_LIBS vtp::record)
