#pragma once
/// @file
/// The graph file's `discovery:` section: every DDS stage of the graph (DdsPublish,
/// DdsSubscribe, those of `publish:` too) discovers its peers through Fast DDS
/// discovery servers instead of multicast (dds/discovery_server.h, docs/multi_host.md):
///
///   discovery: {server: "10.0.0.1:11811"}
///   discovery: {server: ["10.0.0.1:11811", "10.0.0.2:11811"]}   # ids 0 and 1
///
/// It sets the `discovery_server` parameter of each such stage that does not set its
/// own; a bad ADDR:PORT is reported at the section, naming discovery.server and the value.

#include "pipeline/graph_section.h"

namespace vtp::io {

GraphSection DiscoverySection();

}  // namespace vtp::io
