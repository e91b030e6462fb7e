#include "stages/view/view_section.h"

#include <string>
#include <utility>

#include "stages/view/view.h"
#include "stages/view/view_streams.h"

namespace vtp {
namespace {

constexpr std::size_t kViewEdgeCapacity = 16;

void ExpandView(const YAML::Node& node, SectionContext& context) {
  GraphConfig& config = context.config();
  if (!node.IsMap()) {
    context.Problem(node, "'view' must be a map {listen, streams, max_rate_hz, ...}");
    return;
  }
  StageConfig s;
  s.name = "view";
  if (config.FindStage(s.name)) {
    context.Problem(node, "the view section makes a stage 'view', which the file also defines");
    return;
  }
  ConnectionConfig edge;
  edge.capacity = kViewEdgeCapacity;
  edge.overflow = Overflow::kDropOldest;
  edge.overflow_set = true;
  context.EdgeOptions(node, edge);
  s.kind = std::string(View::kKind);
  s.position = s.kind_position = PositionOf(node);
  // The group the section makes polls (kPoll): woken for every message, View's thread
  // would cost its producers a wake-up each (docs/runtime.md).
  const bool makes_group = !node["group"] && config.FindGroup("view") == nullptr;
  s.group = context.Group(node, "view", s.group_position);
  if (makes_group) {
    for (GroupConfig& g : config.groups) {
      if (g.name == s.group) g.wait = WaitStrategy::kPoll;
    }
  }
  s.params = SectionContext::PassThroughParams(node, {"group", "capacity", "overflow"});
  s.type_param = "types";
  s.type_param_is_list = true;
  const YAML::Node streams = node["streams"];
  if (!streams) {
    s.tap_types = [](std::string_view type) { return view_internal::IsViewableType(type); };
    s.tap_param = "streams";
    s.tap_capacity = edge.capacity;
    s.tap_overflow = edge.overflow;
    config.stages.push_back(std::move(s));
    return;
  }
  if (!streams.IsSequence()) {
    context.Problem(streams, "'streams' of 'view' must be a list of stage.port");
    return;
  }
  for (const YAML::Node& stream : streams) {
    ConnectionConfig c = edge;
    c.position = PositionOf(stream);
    if (!context.PortRef(stream, c.from, "view stream")) continue;
    c.to = {s.name, c.from.ToString(), c.position};
    s.type_sources.push_back(c.from);
    config.connections.push_back(std::move(c));
  }
  config.stages.push_back(std::move(s));
}

}  // namespace

GraphSection ViewSection() {
  return {"view",
          "{listen, streams: [stage.port, ...], max_rate_hz} serves the streams live (Foxglove "
          "WebSocket and the page at http://listen/; one View stage \"view\"; every showable "
          "output when streams is left out)",
          ExpandView};
}

}  // namespace vtp
