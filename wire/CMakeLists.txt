# vtp::wire: the wire-type registry (in-process payloads <-> protobuf bytes) and the
# hand-written codecs of the hot types (contact_set_wire, twist_wire).
vtp_add_library(NAME wire
  SOURCES wire_type.cpp wire_types.cpp contact_set_wire.cpp twist_wire.cpp
  PUBLIC_LIBS vtp::pipeline vtp::schemas)
