# vtp::io: the tactile sinks, FrameSink and ContactSink.
vtp_add_library(NAME io SOURCES frame_sink.cpp contact_sink.cpp
  PUBLIC_LIBS vtp::pipeline vtp::tactile)
