#include "pipeline/graph.h"

#include <algorithm>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

namespace vtp {

namespace {

/// The port named `port` on the wanted side, else one of that name on the other side (so
/// the error can say "not an input"), else nullptr. An input and an output may share a name.
const PortInfo* FindPort(const std::vector<PortInfo>& ports, std::string_view port,
                         bool want_input) {
  const PortInfo* other_side = nullptr;
  for (const PortInfo& p : ports) {
    if (p.name != port) continue;
    if (p.is_input == want_input) return &p;
    other_side = &p;
  }
  return other_side;
}

std::string PortList(const std::vector<PortInfo>& ports, bool inputs) {
  std::string out;
  for (const PortInfo& p : ports) {
    if (p.is_input == inputs) out += (out.empty() ? "" : ", ") + p.name;
  }
  return out.empty() ? "none" : out;
}

}  // namespace

std::unique_ptr<Graph> Graph::Load(const std::string& path, const Catalog& catalog,
                                   const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw GraphError({{path, 0, 0, "", "cannot open the graph file"}});
  std::stringstream text;
  text << in.rdbuf();
  return FromText(text.str(), path, catalog, overrides);
}

std::unique_ptr<Graph> Graph::FromText(const std::string& text, const std::string& file,
                                       const Catalog& catalog,
                                       const std::vector<std::string>& overrides) {
  std::unique_ptr<Graph> graph(new Graph());
  std::vector<Diagnostic> diagnostics;
  graph->config_ = ParseGraphConfig(text, file, diagnostics, &catalog.sections());
  ApplyOverrides(graph->config_, overrides, diagnostics);
  graph->Build(diagnostics, catalog);
  if (!diagnostics.empty()) {
    // In file order (line, then column); problems with no place in the file (a --set
    // override) last, each group in the order found.
    std::stable_sort(diagnostics.begin(), diagnostics.end(),
                     [](const Diagnostic& a, const Diagnostic& b) {
                       const auto key = [](const Diagnostic& d) {
                         return std::make_tuple(d.line == 0, d.line, d.column);
                       };
                       return key(a) < key(b);
                     });
    throw GraphError(std::move(diagnostics));
  }
  graph->Connect();
  graph->Order();
  return graph;
}

void Graph::Build(std::vector<Diagnostic>& diagnostics, const Catalog& catalog) {
  const std::string& file = config_.file;
  std::map<std::string, const KindInfo*> kind_of;
  std::map<std::string, std::vector<PortInfo>> ports_of;
  for (StageConfig& s : config_.stages) {
    const KindInfo* kind = catalog.Find(s.kind);
    if (kind == nullptr) {
      if (!s.kind.empty()) {
        const std::string hint = catalog.Suggest(s.kind);
        diagnostics.push_back({file, s.kind_position.line, s.kind_position.column, s.name,
                               "unknown stage kind '" + s.kind + "'" +
                                   (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
                                   "; `vtpipe stages` lists the kinds"});
      }
      owned_.push_back(nullptr);
      continue;
    }
    YAML::Node params = s.params;
    if (s.tap_types) TapOutputs(s, params);
    if (!s.type_sources.empty() && !InferPortTypes(s, params)) {
      owned_.push_back(nullptr);  // a source port is wrong: its connection reports it
      continue;
    }
    kind_of[s.name] = kind;
    std::vector<ParamProblem> problems;
    std::unique_ptr<Stage> stage = kind->make(params, problems);
    for (const ParamProblem& p : problems) {
      // A problem with a value set by --set is reported against that argument.
      const std::string* override_arg = nullptr;
      for (const std::string& o : s.overrides) {
        if (!p.field.empty() && o.starts_with(s.name + "." + p.field + "=")) override_arg = &o;
      }
      if (override_arg) {
        diagnostics.push_back({"--set " + *override_arg, 0, 0, s.name, p.message});
        continue;
      }
      const SourcePosition at = p.position.line ? p.position : s.position;
      diagnostics.push_back({file, at.line, at.column, s.name, p.message});
    }
    if (stage) {
      stage->set_name(s.name);
      ports_of[s.name] = DescribePorts(*stage);  // a stage's ports may depend on its params
    } else if (!kind->dynamic_ports) {
      ports_of[s.name] = kind->ports;  // still check the connections of a misconfigured stage
    }
    owned_.push_back(std::move(stage));
  }

  // Connections, checked against the catalog's port lists so that they are checked even
  // when a stage's parameters were wrong.
  std::map<std::string, const ConnectionConfig*> input_connected_by;
  std::set<std::string> latest_inputs;
  std::vector<const ConnectionConfig*> accepted;  // the connections that will be wired
  for (ConnectionConfig& c : config_.connections) {
    bool ok = true;
    const PortInfo* ports[2] = {nullptr, nullptr};
    const PortRef* refs[2] = {&c.from, &c.to};
    for (int side = 0; side < 2; ++side) {
      const PortRef& ref = *refs[side];
      const bool want_input = side == 1;
      auto report = [&](const std::string& message) {
        diagnostics.push_back({file, ref.position.line, ref.position.column, ref.stage, message});
        ok = false;
      };
      if (config_.FindStage(ref.stage) == nullptr) {
        report("unknown stage '" + ref.stage + "' in '" + ref.ToString() + "'");
        continue;
      }
      auto kind = kind_of.find(ref.stage);
      auto stage_ports = ports_of.find(ref.stage);
      if (kind == kind_of.end() || stage_ports == ports_of.end()) {
        ok = false;  // unknown kind or misconfigured stage, reported above
        continue;
      }
      const PortInfo* port = FindPort(stage_ports->second, ref.port, want_input);
      if (port == nullptr || port->is_input != want_input) {
        const std::string role = want_input ? "input" : "output";
        report(std::string(port ? "'" + ref.ToString() + "' is not an " + role
                                : "unknown port '" + ref.ToString() + "'") +
               "; " + kind->second->kind + " " + role +
               "s: " + PortList(stage_ports->second, want_input));
        continue;
      }
      ports[side] = port;
    }
    const std::string key = c.to.ToString();
    // A connection already reported as wrong still counts as connecting its input, so
    // the input is not also reported as unconnected.
    if (!ok) {
      if (ports[1] != nullptr) input_connected_by.emplace(key, &c);
      continue;
    }
    const PortInfo& from = *ports[0];
    const PortInfo& to = *ports[1];
    if (from.type != to.type) {
      input_connected_by.emplace(key, &c);
      diagnostics.push_back({file, c.position.line, c.position.column, c.to.stage,
                             "port types differ: '" + c.from.ToString() + "' emits " + from.type +
                                 " but '" + c.to.ToString() + "' takes " + to.type});
      continue;
    }
    if (auto first = input_connected_by.find(key); first != input_connected_by.end()) {
      diagnostics.push_back({file, c.position.line, c.position.column, c.to.stage,
                             "input '" + key + "' is connected twice (first at line " +
                                 std::to_string(first->second->position.line) +
                                 "); fan-in needs one input per producer"});
      continue;
    }
    input_connected_by[key] = &c;
    accepted.push_back(&c);
    if (to.mode == InputMode::kLatest) {
      latest_inputs.insert(key);
      if (c.overflow_set && c.overflow == Overflow::kBlock) {
        diagnostics.push_back({file, c.position.line, c.position.column, c.to.stage,
                               "'" + key +
                                   "' is a latest input, which keeps only the newest "
                                   "message: overflow must be drop_oldest or drop_newest"});
      }
      if (!c.overflow_set) c.overflow = Overflow::kDropOldest;
    }
  }
  for (const StageConfig& s : config_.stages) {
    auto stage_ports = ports_of.find(s.name);
    if (stage_ports == ports_of.end()) continue;
    for (const PortInfo& p : stage_ports->second) {
      if (p.is_input && !p.optional && !input_connected_by.count(s.name + "." + p.name)) {
        diagnostics.push_back(
            {file, s.position.line, s.position.column, s.name,
             "input '" + p.name + "' (" + p.type + ") is not connected, and it is not optional"});
      }
    }
  }
  CheckCycles(accepted, latest_inputs, diagnostics);
}

void Graph::TapOutputs(StageConfig& s, YAML::Node& params) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const std::unique_ptr<Stage>& stage : owned_) {
    if (stage == nullptr) continue;
    for (const OutputPortBase* o : stage->outputs()) {
      if (!s.tap_types(o->type_name())) continue;
      ConnectionConfig c;
      c.from = {stage->name(), o->name(), s.position};
      c.to = {s.name, c.from.ToString(), s.position};
      c.capacity = s.tap_capacity;
      c.overflow = s.tap_overflow;
      c.overflow_set = true;
      c.position = s.position;
      list.push_back(c.from.ToString());
      s.type_sources.push_back(c.from);
      config_.connections.push_back(std::move(c));
    }
  }
  params[s.tap_param] = list;
}

bool Graph::InferPortTypes(const StageConfig& s, YAML::Node& params) const {
  YAML::Node types(YAML::NodeType::Sequence);
  for (const PortRef& ref : s.type_sources) {
    const Stage* source = FindStage(ref.stage);
    const OutputPortBase* port = nullptr;
    if (source != nullptr) {
      for (const OutputPortBase* o : source->outputs()) {
        if (o->name() == ref.port) port = o;
      }
    }
    if (port == nullptr) return false;
    types.push_back(std::string(port->type_name()));
  }
  // The params of a publish or record stage are a map the parser made for it, so it is
  // filled in place (its values keep their positions in the file).
  params[s.type_param] = s.type_param_is_list ? types : types[0];
  return true;
}

void Graph::CheckCycles(const std::vector<const ConnectionConfig*>& connections,
                        const std::set<std::string>& latest_inputs,
                        std::vector<Diagnostic>& diagnostics) {
  // Adjacency over queue connections only: a latest input breaks a cycle legally.
  const std::size_t n = config_.stages.size();
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < n; ++i) index[config_.stages[i].name] = i;
  std::vector<std::vector<std::size_t>> next(n);
  for (const ConnectionConfig* c : connections) {
    auto from = index.find(c->from.stage);
    auto to = index.find(c->to.stage);
    if (from == index.end() || to == index.end()) continue;
    if (!latest_inputs.count(c->to.ToString())) next[from->second].push_back(to->second);
  }
  std::vector<int> color(n, 0);  // 0 new, 1 on stack, 2 done
  std::vector<std::size_t> stack;
  std::vector<bool> reported(n, false);
  std::function<void(std::size_t)> visit = [&](std::size_t u) {
    color[u] = 1;
    stack.push_back(u);
    for (std::size_t v : next[u]) {
      if (color[v] == 1 && !reported[v]) {
        std::string path;
        auto start = std::find(stack.begin(), stack.end(), v);
        for (auto it = start; it != stack.end(); ++it) {
          path += config_.stages[*it].name + " -> ";
          reported[*it] = true;
        }
        path += config_.stages[v].name;
        const SourcePosition p = config_.stages[v].position;
        diagnostics.push_back({config_.file, p.line, p.column, config_.stages[v].name,
                               "cycle without a latest input: " + path +
                                   " (a feedback edge must end in a latest input)"});
      } else if (color[v] == 0) {
        visit(v);
      }
    }
    stack.pop_back();
    color[u] = 2;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (color[i] == 0) visit(i);
  }
}

void Graph::Connect() {
  for (const ConnectionConfig& c : config_.connections) {
    Stage* from = FindStage(c.from.stage);
    Stage* to = FindStage(c.to.stage);
    OutputPortBase* out = nullptr;
    InputPortBase* in = nullptr;
    for (OutputPortBase* o : from->outputs()) {
      if (o->name() == c.from.port) out = o;
    }
    for (InputPortBase* i : to->inputs()) {
      if (i->name() == c.to.port) in = i;
    }
    VTP_CHECK(out != nullptr && in != nullptr);
    edges_.push_back(ConnectPorts(*out, *in, c.capacity, c.overflow));
  }
}

void Graph::Order() {
  // Kahn's algorithm over queue edges; ties go to file order, so the order (and so a
  // simulated run) is the same every time.
  const std::size_t n = owned_.size();
  std::vector<int> pending(n, 0);
  auto index_of = [&](const Stage* s) {
    for (std::size_t i = 0; i < n; ++i) {
      if (owned_[i].get() == s) return i;
    }
    VTP_CHECK(false);
    return n;
  };
  for (const auto& s : owned_) {
    for (const InputPortBase* in : s->inputs()) {
      if (in->connected() && in->mode() == InputMode::kQueue) ++pending[index_of(s.get())];
    }
  }
  std::vector<bool> placed(n, false);
  while (order_.size() < n) {
    std::size_t pick = n;
    for (std::size_t i = 0; i < n && pick == n; ++i) {
      if (!placed[i] && pending[i] == 0) pick = i;
    }
    VTP_CHECK(pick < n);  // cycles were rejected
    placed[pick] = true;
    order_.push_back(owned_[pick].get());
    for (const OutputPortBase* out : owned_[pick]->outputs()) {
      for (const EdgeBase* e : out->edges()) {
        for (const InputPortBase* in : e->consumer->inputs()) {
          if (in->edge() == e && in->mode() == InputMode::kQueue) --pending[index_of(e->consumer)];
        }
      }
    }
  }
  group_of_.assign(n, -1);
  for (const GroupConfig& g : config_.groups) {
    StageGroup group{g, {}};
    for (Stage* s : order_) {
      if (config_.FindStage(s->name())->group == g.name) group.stages.push_back(s);
    }
    if (group.stages.empty()) continue;
    for (Stage* s : group.stages) group_of_[index_of(s)] = static_cast<int>(groups_.size());
    groups_.push_back(std::move(group));
  }
}

int Graph::GroupOf(const Stage* stage) const {
  for (std::size_t i = 0; i < owned_.size(); ++i) {
    if (owned_[i].get() == stage) return group_of_[i];
  }
  return -1;
}

Stage* Graph::FindStage(std::string_view name) const {
  for (const auto& s : owned_) {
    if (s && s->name() == name) return s.get();
  }
  return nullptr;
}

void Graph::SetClock(const Clock* clock) {
  for (const auto& s : owned_) s->set_clock(clock);
}

}  // namespace vtp
