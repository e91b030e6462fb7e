# vtp::dds: the Fast DDS bridge. It and the libraries above it are the only ones that link
# Fast DDS; vtp::pipeline stays free of it (docs/design.md).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(OpenSSL REQUIRED)  # security.cpp checks the DDS Security files

vtp_add_library(NAME dds
  SOURCES
    bytes_reader.cpp
    bytes_writer.cpp
    initial_peers.cpp
    octet_topic_type.cpp
    participant.cpp
    participant_cache.cpp
    discovery_server.cpp
    topic_discovery.cpp
    qos_profile.cpp
    security.cpp
  PUBLIC_LIBS vtp::pipeline fastrtps fastcdr
  PRIVATE_LIBS OpenSSL::Crypto)
add_subdirectory(ros2)
