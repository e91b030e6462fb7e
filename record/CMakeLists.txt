# vtp::record: the .vtlog format (docs/vtlog.md). Protobuf only for descriptors and
# dynamic decoding; no OpenCV, no DDS, no stages.
vtp_add_library(NAME record
  SOURCES crc32c.cpp log_writer.cpp log_reader.cpp schema_set.cpp byte_ring.cpp
  PUBLIC_LIBS protobuf::libprotobuf Threads::Threads)
