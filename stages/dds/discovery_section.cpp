#include "stages/dds/discovery_section.h"

#include <string>

#include "dds/discovery_server.h"
#include "stages/dds/dds_publish.h"
#include "stages/dds/dds_subscribe.h"

namespace vtp::io {
namespace {

constexpr const char* kShape =
    "'discovery' must be a map {server: \"ADDR:PORT\"} or {server: [\"ADDR:PORT\", ...]}";

/// The servers `node` lists, as DiscoveryConfig::ToString(); "" after reporting a problem.
std::string ServersOf(const YAML::Node& node, SectionContext& context) {
  if (!node.IsMap()) {
    context.Problem(node, kShape);
    return "";
  }
  for (const auto& entry : node) {
    const std::string key = entry.first.Scalar();
    if (key != "server") {
      context.Problem(entry.first, "unknown key '" + key + "' in discovery (allowed: server)");
      return "";
    }
  }
  const YAML::Node server = node["server"];
  if (!server) {
    context.Problem(node, std::string(kShape) + ": 'server' is missing");
    return "";
  }
  dds::DiscoveryConfig config;
  try {
    if (server.IsScalar()) {
      config.servers.push_back(dds::ParseDiscoveryServer(server.Scalar(), "discovery.server"));
    } else if (server.IsSequence() && server.size() > 0) {
      int position = 0;
      for (const YAML::Node& item : server) {
        if (!item.IsScalar()) {
          context.Problem(item, "discovery.server: each item must be \"ADDR:PORT\"");
          return "";
        }
        config.servers.push_back(
            dds::ParseDiscoveryServer(item.Scalar(), "discovery.server", position++));
      }
    } else {
      context.Problem(server, std::string(kShape) + " (a non-empty list)");
      return "";
    }
  } catch (const ConfigError& e) {
    context.Problem(server, e.what());
    return "";
  }
  return config.ToString();
}

void ExpandDiscovery(const YAML::Node& node, SectionContext& context) {
  const std::string servers = ServersOf(node, context);
  if (servers.empty()) return;
  for (StageConfig& s : context.config().stages) {
    if (s.kind != DdsPublish::kKind && s.kind != DdsSubscribe::kKind) continue;
    if (!s.params || s.params.IsNull()) s.params = YAML::Node(YAML::NodeType::Map);
    if (!s.params.IsMap() || s.params["discovery_server"]) continue;
    s.params["discovery_server"] = servers;
  }
}

}  // namespace

GraphSection DiscoverySection() {
  return {"discovery",
          "{server: \"ADDR:PORT\" or a list}: every DDS stage discovers through Fast DDS "
          "discovery servers instead of multicast (docs/multi_host.md)",
          ExpandDiscovery};
}

}  // namespace vtp::io
