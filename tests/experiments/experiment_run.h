#pragma once
// Runs one of the experiment graphs (graphs/seed_*.yaml) unchanged but for parameter
// overrides, under its simulated clock, with an ExperimentProbe stage tapped onto the
// streams the acceptance test judges (fan-out: the graph's own edges are untouched).

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/stage.h"
#include "stages/fusion/fusion_types.h"
#include "stages/plant/plant_types.h"
#include "stages/supervisor/grasp_types.h"
#include "stages/tactile/tactile_frame.h"
#include "stages/vision/servo_types.h"

namespace vtp::testing {

struct ProbeParams {
  template <class V>
  void Visit(V&) {}
};

/// Keeps every message it is given, in order, with its origin time.
class ExperimentProbe final : public StageOf<ExperimentProbe> {
 public:
  using Params = ProbeParams;
  static constexpr std::string_view kKind = "ExperimentProbe";
  static constexpr std::string_view kDoc = "test: keeps what the acceptance test judges";
  explicit ExperimentProbe(const Params&) {}
  void Process() override;

  InputPort<PlantTruth> truth{*this, "truth", InputMode::kQueue, true};
  InputPort<PhaseEvent> phases{*this, "phases", InputMode::kQueue, true};
  InputPort<GripperCommand> command{*this, "command", InputMode::kQueue, true};
  InputPort<TactileEvent> events_left{*this, "events_left", InputMode::kQueue, true};
  InputPort<TactileEvent> events_right{*this, "events_right", InputMode::kQueue, true};
  InputPort<Twist> twist{*this, "twist", InputMode::kQueue, true};
  InputPort<PointCloud> cloud{*this, "cloud", InputMode::kQueue, true};
  InputPort<ServoStatus> servo{*this, "servo", InputMode::kQueue, true};

  std::vector<PlantTruth> truths;
  std::vector<PhaseEvent> phase_events;
  std::vector<GripperCommand> commands;
  std::vector<TactileEvent> tactile_events;
  std::vector<double> tactile_event_times_s;  ///< origin time of each tactile event
  std::vector<Twist> twists;
  std::vector<ServoStatus> servo_statuses;
  std::vector<double> servo_times_s;  ///< origin time of each servo status
  PointCloud last_cloud;
  bool has_cloud = false;
};

struct ExperimentRun {
  std::unique_ptr<Graph> graph;
  ExperimentProbe* probe = nullptr;
  std::string failure;  ///< empty when the graph loaded and ran to the end
};

/// `overrides`: "stage.param" → YAML value text (VTP_EXPERIMENT_SET="stage.param=value;..."
/// adds more, for exploring a run by hand). `taps`: "stage.port" → probe port.
/// `edit`, when given, rewrites the parsed graph before the probe is added (e.g. a
/// baseline stage in place of another).
ExperimentRun RunExperiment(const std::string& graph_file, double duration_s,
                            const std::map<std::string, std::string>& overrides,
                            const std::vector<std::pair<std::string, std::string>>& taps,
                            const std::function<void(YAML::Node&)>& edit = {});

/// Removes the stage `name` and every connection to or from it.
void RemoveStage(YAML::Node& root, const std::string& name);
/// Appends a connection {from, to, capacity, overflow}.
void Connect(YAML::Node& root, const std::string& from, const std::string& to, int capacity = 64,
             const std::string& overflow = "block");

/// The phases entered, in order (PhaseEvent::to).
std::vector<FusionPhase> PhasesEntered(const ExperimentProbe& probe);

}  // namespace vtp::testing
