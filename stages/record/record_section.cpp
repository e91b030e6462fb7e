#include "stages/record/record_section.h"

#include <string>
#include <utility>

#include "stages/record/record.h"

namespace vtp {
namespace {

void ExpandRecord(const YAML::Node& node, SectionContext& context) {
  GraphConfig& config = context.config();
  if (!node.IsMap()) {
    context.Problem(node, "'record' must be a map {path, streams, ...}");
    return;
  }
  const YAML::Node streams = node["streams"];
  if (!streams || !streams.IsSequence() || streams.size() == 0) {
    context.Problem(streams ? streams : node, "'record' needs 'streams', a list of stage.port");
    return;
  }
  StageConfig s;
  s.name = "record";
  if (config.FindStage(s.name)) {
    context.Problem(node, "the record section makes a stage 'record', which the file also defines");
    return;
  }
  ConnectionConfig edge;
  edge.capacity = 1024;
  edge.overflow = Overflow::kBlock;
  edge.overflow_set = true;
  context.EdgeOptions(node, edge);
  s.kind = std::string(Record::kKind);
  s.position = s.kind_position = PositionOf(node);
  s.group = context.Group(node, "record", s.group_position);
  s.params = SectionContext::PassThroughParams(node, {"group", "capacity", "overflow"});
  s.type_param = "types";
  s.type_param_is_list = true;
  for (const YAML::Node& stream : streams) {
    ConnectionConfig c = edge;
    c.position = PositionOf(stream);
    if (!context.PortRef(stream, c.from, "record stream")) continue;
    c.to = {s.name, c.from.ToString(), c.position};
    s.type_sources.push_back(c.from);
    config.connections.push_back(std::move(c));
  }
  config.stages.push_back(std::move(s));
}

}  // namespace

GraphSection RecordSection() {
  return {"record",
          "{path, streams: [stage.port, ...]} records the streams to a .vtlog (one Record "
          "stage \"record\", lossless)",
          ExpandRecord};
}

}  // namespace vtp
