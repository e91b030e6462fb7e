#include "tests/experiments/experiment_run.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "pipeline/config_error.h"
#include "stages/builtin_catalog.h"

namespace vtp::testing {

void ExperimentProbe::Process() {
  Message<PlantTruth> t;
  while (truth.Read(t)) truths.push_back(t.payload);
  Message<PhaseEvent> p;
  while (phases.Read(p)) phase_events.push_back(p.payload);
  Message<GripperCommand> c;
  while (command.Read(c)) commands.push_back(c.payload);
  Message<TactileEvent> e;
  for (InputPort<TactileEvent>* port : {&events_left, &events_right}) {
    while (port->Read(e)) {
      tactile_events.push_back(e.payload);
      tactile_event_times_s.push_back(1e-9 * static_cast<double>(e.origin_ns));
    }
  }
  Message<Twist> w;
  while (twist.Read(w)) twists.push_back(w.payload);
  Message<ServoStatus> s;
  while (servo.Read(s)) {
    servo_statuses.push_back(s.payload);
    servo_times_s.push_back(1e-9 * static_cast<double>(s.origin_ns));
  }
  Message<PointCloud> m;
  while (cloud.Read(m)) {
    last_cloud = m.payload;
    has_cloud = true;
  }
}

ExperimentRun RunExperiment(const std::string& graph_file, double duration_s,
                            const std::map<std::string, std::string>& overrides,
                            const std::vector<std::pair<std::string, std::string>>& taps,
                            const std::function<void(YAML::Node&)>& edit) {
  ExperimentRun run;
  YAML::Node root;
  try {
    root = YAML::LoadFile(graph_file);
  } catch (const YAML::Exception& e) {
    run.failure = graph_file + ": " + e.what();
    return run;
  }
  std::map<std::string, std::string> all = overrides;
  if (const char* extra = std::getenv("VTP_EXPERIMENT_SET")) {  // "stage.param=value;..."
    std::stringstream list(extra);
    std::string item;
    while (std::getline(list, item, ';')) {
      const auto eq = item.find('=');
      if (eq != std::string::npos) all[item.substr(0, eq)] = item.substr(eq + 1);
    }
  }
  for (const auto& [key, value] : all) {
    const auto dot = key.find('.');
    root["stages"][key.substr(0, dot)]["params"][key.substr(dot + 1)] = YAML::Load(value);
  }
  root.remove("record");  // the test's probe keeps what it judges; no file is written
  if (edit) edit(root);
  YAML::Node probe;
  probe["kind"] = std::string(ExperimentProbe::kKind);
  if (root["groups"]) probe["group"] = root["groups"].begin()->first.as<std::string>();
  root["stages"]["probe"] = probe;
  for (const auto& [from, port] : taps) {
    YAML::Node edge;
    edge["from"] = from;
    edge["to"] = "probe." + port;
    edge["capacity"] = 1024;
    edge["overflow"] = "block";
    root["connections"].push_back(edge);
  }
  std::ostringstream text;
  text << root;
  Catalog catalog = BuiltinCatalog();
  catalog.Add<ExperimentProbe>();
  try {
    run.graph = Graph::FromText(text.str(), graph_file, catalog);
  } catch (const ConfigError& e) {
    run.failure = e.what();
    return run;
  }
  run.probe = dynamic_cast<ExperimentProbe*>(run.graph->FindStage("probe"));
  Executor executor(*run.graph, RunOptions{duration_s, 0, false, 32});
  executor.Start();
  if (!executor.WaitFor(static_cast<std::int64_t>(600e9))) {
    executor.RequestStop();
    run.failure = "the run did not end";
  }
  executor.Join();
  if (executor.failure()) {
    run.failure = executor.failure()->stage + ": " + executor.failure()->message;
  }
  return run;
}

void RemoveStage(YAML::Node& root, const std::string& name) {
  root["stages"].remove(name);
  YAML::Node kept(YAML::NodeType::Sequence);
  const std::string prefix = name + ".";
  for (const YAML::Node& c : root["connections"]) {
    const auto from = c["from"].as<std::string>(), to = c["to"].as<std::string>();
    if (from.rfind(prefix, 0) != 0 && to.rfind(prefix, 0) != 0) kept.push_back(c);
  }
  root["connections"] = kept;
}

void Connect(YAML::Node& root, const std::string& from, const std::string& to, int capacity,
             const std::string& overflow) {
  YAML::Node edge;
  edge["from"] = from;
  edge["to"] = to;
  edge["capacity"] = capacity;
  edge["overflow"] = overflow;
  root["connections"].push_back(edge);
}

std::vector<FusionPhase> PhasesEntered(const ExperimentProbe& probe) {
  std::vector<FusionPhase> out;
  for (const PhaseEvent& e : probe.phase_events) out.push_back(e.to);
  return out;
}

}  // namespace vtp::testing
