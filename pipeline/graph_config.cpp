#include "pipeline/graph_config.h"

#include <algorithm>
#include <charconv>

#include "pipeline/graph_section.h"
#include "pipeline/ring_buffer.h"

namespace vtp {

std::string_view ClockModeName(ClockMode mode) {
  switch (mode) {
    case ClockMode::kRealtime:
      return "realtime";
    case ClockMode::kSimulated:
      return "simulated";
    case ClockMode::kReplay:
      return "replay";
  }
  return "?";
}

namespace {

/// "realtime", "simulated" or "replay" → `out`; false (and `out` unchanged) otherwise.
bool ParseClockMode(const std::string& name, ClockMode& out) {
  for (const ClockMode m : {ClockMode::kRealtime, ClockMode::kSimulated, ClockMode::kReplay}) {
    if (name == ClockModeName(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

std::string UnknownClock(const std::string& name) {
  return "unknown clock '" + name + "' (allowed: realtime, simulated, replay)";
}

}  // namespace

std::string_view WaitStrategyName(WaitStrategy wait) {
  switch (wait) {
    case WaitStrategy::kSpin:
      return "spin";
    case WaitStrategy::kSpinThenPark:
      return "spin_then_park";
    case WaitStrategy::kPark:
      return "park";
    case WaitStrategy::kPoll:
      return "poll";
  }
  return "?";
}

const StageConfig* GraphConfig::FindStage(std::string_view name) const {
  for (const StageConfig& s : stages) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

const GroupConfig* GraphConfig::FindGroup(std::string_view name) const {
  for (const GroupConfig& g : groups) {
    if (g.name == name) return &g;
  }
  return nullptr;
}

namespace {

/// Checks that every key of `map` is in `allowed`, reporting the others.
void CheckKeys(const YAML::Node& map, const std::vector<std::string_view>& allowed,
               std::string_view where, GraphReporter& report, const std::string& stage = "") {
  std::string list;
  for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  for (const auto& entry : map) {
    const std::string key = entry.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      report.At(entry.first,
                "unknown key '" + key + "' in " + std::string(where) + " (allowed: " + list + ")",
                stage);
    }
  }
}

bool ScalarOf(const YAML::Node& node, std::string& out) {
  if (!node.IsScalar()) return false;
  out = node.Scalar();
  return true;
}

bool ParseInt(const std::string& text, long long& out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

void ParseGroups(const YAML::Node& node, GraphConfig& config, GraphReporter& report) {
  if (!node.IsMap()) {
    report.At(node, "'groups' must be a map of group name: {cpu, wait, priority, lock_memory}");
    return;
  }
  for (const auto& entry : node) {
    GroupConfig g;
    g.name = entry.first.Scalar();
    g.position = PositionOf(entry.first);
    if (config.FindGroup(g.name)) {
      report.At(entry.first, "duplicate group name '" + g.name + "'");
      continue;
    }
    const YAML::Node& body = entry.second;
    if (body.IsMap()) {
      CheckKeys(body, {"cpu", "wait", "priority", "lock_memory"}, "group '" + g.name + "'", report);
      if (const YAML::Node cpu = body["cpu"]) {
        long long v = 0;
        if (!cpu.IsScalar() || !ParseInt(cpu.Scalar(), v) || v < -1 || v > 1023) {
          report.At(cpu, "group '" + g.name + "': cpu must be a core index 0..1023 (or -1)");
        } else {
          g.cpu = static_cast<int>(v);
        }
      }
      if (const YAML::Node wait = body["wait"]) {
        std::string w;
        ScalarOf(wait, w);
        if (w == "spin") {
          g.wait = WaitStrategy::kSpin;
        } else if (w == "spin_then_park") {
          g.wait = WaitStrategy::kSpinThenPark;
        } else if (w == "park") {
          g.wait = WaitStrategy::kPark;
        } else if (w == "poll") {
          g.wait = WaitStrategy::kPoll;
        } else {
          report.At(wait, "group '" + g.name + "': unknown wait strategy '" + w +
                              "' (allowed: spin, spin_then_park, park, poll)");
        }
      }
      if (const YAML::Node priority = body["priority"]) {
        long long v = 0;
        if (!priority.IsScalar() || !ParseInt(priority.Scalar(), v) || v < 1 || v > 99) {
          report.At(priority, "group '" + g.name +
                                  "': priority must be a SCHED_FIFO priority 1..99 (omit it for "
                                  "the default scheduler)");
        } else {
          g.priority = static_cast<int>(v);
        }
      }
      if (const YAML::Node lock = body["lock_memory"]) {
        if (!lock.IsScalar() || !YAML::convert<bool>::decode(lock, g.lock_memory)) {
          report.At(lock, "group '" + g.name + "': lock_memory must be true or false");
        }
      }
    } else if (!body.IsNull()) {
      report.At(body, "group '" + g.name + "' must be a map {cpu, wait, priority, lock_memory}");
    }
    config.groups.push_back(std::move(g));
  }
}

void ParseStages(const YAML::Node& node, GraphConfig& config, GraphReporter& report) {
  if (!node.IsMap()) {
    report.At(node, "'stages' must be a map of stage name: {kind, group, params}");
    return;
  }
  for (const auto& entry : node) {
    StageConfig s;
    s.name = entry.first.Scalar();
    s.position = PositionOf(entry.first);
    if (const StageConfig* first = config.FindStage(s.name)) {
      report.At(entry.first,
                "duplicate stage name (first defined at line " +
                    std::to_string(first->position.line) + ")",
                s.name);
      continue;
    }
    if (s.name.empty() || s.name.find('.') != std::string::npos) {
      report.At(entry.first, "a stage name must be non-empty and contain no '.'", s.name);
      continue;
    }
    const YAML::Node& body = entry.second;
    if (!body.IsMap()) {
      report.At(body, "a stage must be a map {kind, group, params}", s.name);
      continue;
    }
    CheckKeys(body, {"kind", "group", "params"}, "stage", report, s.name);
    const YAML::Node kind = body["kind"];
    if (!kind || !ScalarOf(kind, s.kind) || s.kind.empty()) {
      report.At(kind ? kind : entry.first, "missing or empty 'kind'", s.name);
    }
    s.kind_position = PositionOf(kind ? kind : entry.first);
    s.group = std::string(kDefaultGroup);
    s.group_position = s.position;
    if (const YAML::Node group = body["group"]) {
      if (!ScalarOf(group, s.group)) report.At(group, "'group' must be a group name", s.name);
      s.group_position = PositionOf(group);
    }
    // `params:` with nothing after it is no params: a null node's position is the next
    // token's (past the end of a stage that ends the file), not a place to point at.
    if (const YAML::Node params = body["params"]; params && !params.IsNull()) s.params = params;
    config.stages.push_back(std::move(s));
  }
}

bool ParsePortRef(const YAML::Node& node, PortRef& out, std::string_view key,
                  GraphReporter& report) {
  std::string text;
  out.position = PositionOf(node);
  const std::size_t dot = ScalarOf(node, text) ? text.find('.') : std::string::npos;
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) {
    report.At(node, "connection '" + std::string(key) + "' must be stage.port, got '" + text + "'");
    return false;
  }
  out.stage = text.substr(0, dot);
  out.port = text.substr(dot + 1);
  return true;
}

/// The `capacity` and `overflow` keys of a connection (or publish/record entry).
void ParseEdgeOptions(const YAML::Node& entry, ConnectionConfig& c, GraphReporter& report) {
  if (const YAML::Node cap = entry["capacity"]) {
    long long v = 0;
    if (!cap.IsScalar() || !ParseInt(cap.Scalar(), v) || v < 2 || v > (1LL << 24) ||
        !IsPowerOfTwo(static_cast<std::size_t>(v))) {
      report.At(cap, "capacity must be a power of two from 2 to 16777216, got '" +
                         (cap.IsScalar() ? cap.Scalar() : std::string("?")) + "'");
    } else {
      c.capacity = static_cast<std::size_t>(v);
    }
  }
  if (const YAML::Node overflow = entry["overflow"]) {
    std::string o;
    ScalarOf(overflow, o);
    c.overflow_set = true;
    if (o == "block") {
      c.overflow = Overflow::kBlock;
    } else if (o == "drop_oldest") {
      c.overflow = Overflow::kDropOldest;
    } else if (o == "drop_newest") {
      c.overflow = Overflow::kDropNewest;
    } else {
      report.At(overflow,
                "unknown overflow policy '" + o + "' (allowed: block, drop_oldest, drop_newest)");
      c.overflow_set = false;
    }
  }
}

void ParseConnections(const YAML::Node& node, GraphConfig& config, GraphReporter& report) {
  if (!node.IsSequence()) {
    report.At(node, "'connections' must be a list of {from, to, capacity, overflow}");
    return;
  }
  for (const YAML::Node& entry : node) {
    ConnectionConfig c;
    c.position = PositionOf(entry);
    if (!entry.IsMap()) {
      report.At(entry, "a connection must be a map {from, to, capacity, overflow}");
      continue;
    }
    CheckKeys(entry, {"from", "to", "capacity", "overflow"}, "connection", report);
    bool ok = true;
    for (const char* key : {"from", "to"}) {
      const YAML::Node ref = entry[key];
      if (!ref) {
        report.At(entry, std::string("connection is missing '") + key + "'");
        ok = false;
      } else {
        ok = ParsePortRef(ref, key[0] == 'f' ? c.from : c.to, key, report) && ok;
      }
    }
    ParseEdgeOptions(entry, c, report);
    if (ok) config.connections.push_back(std::move(c));
  }
}

}  // namespace

bool SectionContext::Scalar(const YAML::Node& node, std::string& out) {
  return ScalarOf(node, out);
}

bool SectionContext::PortRef(const YAML::Node& node, vtp::PortRef& out, std::string_view what) {
  return ParsePortRef(node, out, what, report_);
}

void SectionContext::EdgeOptions(const YAML::Node& entry, ConnectionConfig& c) {
  ParseEdgeOptions(entry, c, report_);
}

std::string SectionContext::Group(const YAML::Node& entry, std::string_view fallback,
                                  SourcePosition& position) {
  std::string group(fallback);
  position = PositionOf(entry);
  if (const YAML::Node g = entry["group"]) {
    if (!ScalarOf(g, group)) report_.At(g, "'group' must be a group name");
    position = PositionOf(g);
    return group;
  }
  if (!config_.FindGroup(group))
    config_.groups.push_back({group, -1, WaitStrategy::kPark, {}, 0, false});
  return group;
}

YAML::Node SectionContext::PassThroughParams(
    const YAML::Node& entry, std::initializer_list<std::string_view> consumed,
    std::initializer_list<std::pair<std::string_view, std::string_view>> renames) {
  YAML::Node params(YAML::NodeType::Map);
  for (const auto& kv : entry) {
    std::string key = kv.first.Scalar();
    if (std::find(consumed.begin(), consumed.end(), key) != consumed.end()) continue;
    for (const auto& [from, to] : renames) {
      if (key == from) key = std::string(to);
    }
    params[key] = kv.second;
  }
  return params;
}

GraphConfig ParseGraphConfig(const std::string& text, const std::string& file,
                             std::vector<Diagnostic>& diagnostics,
                             const std::vector<GraphSection>* sections) {
  GraphConfig config;
  config.file = file;
  GraphReporter report(file, diagnostics);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    report.At({e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
    return config;
  }
  if (!root.IsMap()) {
    report.At(root, "a graph file must be a map with name, clock, groups, stages, connections");
    return config;
  }
  std::vector<std::string_view> keys = {"name", "clock", "groups", "stages", "connections"};
  if (sections) {
    for (const GraphSection& section : *sections) keys.push_back(section.key);
  }
  CheckKeys(root, keys, "the graph", report);
  if (const YAML::Node name = root["name"]) ScalarOf(name, config.name);
  if (const YAML::Node clock = root["clock"]) {
    std::string c;
    ScalarOf(clock, c);
    if (!ParseClockMode(c, config.clock)) report.At(clock, UnknownClock(c));
  }
  if (const YAML::Node groups = root["groups"]) ParseGroups(groups, config, report);
  if (!config.FindGroup(kDefaultGroup)) {
    config.groups.push_back(
        {std::string(kDefaultGroup), -1, WaitStrategy::kSpinThenPark, {}, 0, false});
  }
  if (const YAML::Node stages = root["stages"]) {
    ParseStages(stages, config, report);
  } else {
    report.At(root, "the graph has no 'stages'");
  }
  if (const YAML::Node connections = root["connections"]) {
    ParseConnections(connections, config, report);
  }
  // After the stages and connections, in the catalog's order, so that a section sees
  // every stage of the file (and the port types the loader infers later are there).
  if (sections) {
    SectionContext context(config, report);
    for (const GraphSection& section : *sections) {
      if (const YAML::Node node = root[section.key]) section.expand(node, context);
    }
  }
  for (const StageConfig& s : config.stages) {
    if (!config.FindGroup(s.group)) {
      std::string names;
      for (const GroupConfig& g : config.groups) names += (names.empty() ? "" : ", ") + g.name;
      report.At(s.group_position, "unknown group '" + s.group + "' (groups: " + names + ")",
                s.name);
    }
  }
  return config;
}

void ApplyOverrides(GraphConfig& config, const std::vector<std::string>& overrides,
                    std::vector<Diagnostic>& diagnostics) {
  for (const std::string& o : overrides) {
    const std::size_t eq = o.find('=');
    const std::size_t dot = o.find('.');
    auto fail = [&](const std::string& why) {
      diagnostics.push_back({"--set " + o, 0, 0, "", why});
    };
    if (o.rfind("clock=", 0) == 0) {  // the graph's clock: run a simulated graph live
      const std::string c = o.substr(6);
      if (!ParseClockMode(c, config.clock)) fail(UnknownClock(c));
      continue;
    }
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 ||
        dot + 1 == eq) {
      fail("expected --set stage.param=value or --set clock=realtime|simulated|replay");
      continue;
    }
    const std::string stage = o.substr(0, dot);
    const std::string param = o.substr(dot + 1, eq - dot - 1);
    auto it = std::find_if(config.stages.begin(), config.stages.end(),
                           [&](const StageConfig& s) { return s.name == stage; });
    if (it == config.stages.end()) {
      fail("unknown stage '" + stage + "'");
      continue;
    }
    YAML::Node value;
    try {
      value = YAML::Load(o.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      fail("value is not YAML: " + e.msg);
      continue;
    }
    if (!value.IsDefined() || value.IsNull()) {
      fail("missing value: expected --set stage.param=value");
      continue;
    }
    if (!it->params.IsDefined() || it->params.IsNull())
      it->params = YAML::Node(YAML::NodeType::Map);
    if (!it->params.IsMap()) {
      fail("stage '" + stage + "' params are not a map");
      continue;
    }
    it->params[param] = value;
    it->overrides.push_back(o);
  }
}

}  // namespace vtp
