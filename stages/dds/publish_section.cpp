#include "stages/dds/publish_section.h"

#include <string>
#include <utility>

#include "stages/dds/dds_publish.h"

namespace vtp::io {
namespace {

void ExpandPublish(const YAML::Node& node, SectionContext& context) {
  GraphConfig& config = context.config();
  if (!node.IsSequence()) {
    context.Problem(node, "'publish' must be a list of {from, topic, qos, ...}");
    return;
  }
  for (const YAML::Node& entry : node) {
    if (!entry.IsMap()) {
      context.Problem(entry, "a publish entry must be a map {from, topic, qos, ...}");
      continue;
    }
    std::string topic;
    const YAML::Node topic_node = entry["topic"];
    if (!topic_node || !SectionContext::Scalar(topic_node, topic) || topic.empty()) {
      context.Problem(topic_node ? topic_node : entry, "a publish entry needs a 'topic'");
      continue;
    }
    ConnectionConfig c;
    c.position = PositionOf(entry);
    c.overflow = Overflow::kDropOldest;
    c.overflow_set = true;
    const YAML::Node from = entry["from"];
    if (!from) {
      context.Problem(entry, "publish entry '" + topic + "' is missing 'from' (stage.port)");
      continue;
    }
    if (!context.PortRef(from, c.from, "from")) continue;
    context.EdgeOptions(entry, c);
    StageConfig s;
    s.name = "publish:" + topic;
    if (config.FindStage(s.name)) {
      context.Problem(topic_node, "topic '" + topic + "' is published twice", s.name);
      continue;
    }
    s.kind = std::string(DdsPublish::kKind);
    s.position = s.kind_position = PositionOf(entry);
    s.group = context.Group(entry, "dds", s.group_position);
    s.params = SectionContext::PassThroughParams(entry, {"from", "group", "capacity", "overflow"},
                                                 {{"domain", "domain_id"}});
    s.type_sources = {c.from};
    s.type_param = "type";
    c.to = {s.name, "in", c.position};
    config.stages.push_back(std::move(s));
    config.connections.push_back(std::move(c));
  }
}

}  // namespace

GraphSection PublishSection() {
  return {"publish",
          "each entry {from, topic, qos, ros2, ...} publishes a port over DDS (a DdsPublish "
          "stage \"publish:<topic>\")",
          ExpandPublish};
}

}  // namespace vtp::io
