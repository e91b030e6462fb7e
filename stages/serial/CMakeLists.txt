# vtp::serial: the wire-protocol decoders of SerialTactile (frame_decoder.h).
# vtp::record for its CRC-32C (record/ sits below stages/ in the layers).
vtp_add_library(NAME serial SOURCES dsacon32m_decoder.cpp framed_decoder.cpp crc.cpp
  PUBLIC_LIBS vtp::pipeline PRIVATE_LIBS vtp::record)
