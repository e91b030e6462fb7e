# vtp::record_stages: Record and Replay (.vtlog files through the wire-type registry).
vtp_add_library(NAME record_stages SOURCES record.cpp replay.cpp record_section.cpp
  PUBLIC_LIBS vtp::wire vtp::record)
