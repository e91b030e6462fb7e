#pragma once
/// @file
/// A validated, wired graph: stages built from the catalog, one edge per connection,
/// stages grouped into threads in topological order.

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "pipeline/catalog.h"
#include "pipeline/graph_config.h"
#include "pipeline/stage.h"

namespace vtp {

struct StageGroup {
  GroupConfig config;
  std::vector<Stage*> stages;  // topological order
};

class Graph {
 public:
  /// Loads, checks and wires a graph file. Throws GraphError with every problem found
  /// (file:line:col, stage, rule) before anything runs.
  static std::unique_ptr<Graph> Load(const std::string& path, const Catalog& catalog,
                                     const std::vector<std::string>& overrides = {});
  /// The same from text; `file` labels messages.
  static std::unique_ptr<Graph> FromText(const std::string& text, const std::string& file,
                                         const Catalog& catalog,
                                         const std::vector<std::string>& overrides = {});

  const GraphConfig& config() const { return config_; }
  const std::string& name() const { return config_.name; }
  ClockMode clock_mode() const { return config_.clock; }

  /// All stages in topological order (edges into `latest` inputs do not order).
  const std::vector<Stage*>& stages() const { return order_; }
  const std::vector<std::unique_ptr<EdgeBase>>& edges() const { return edges_; }
  std::vector<StageGroup>& groups() { return groups_; }
  const std::vector<StageGroup>& groups() const { return groups_; }
  /// The group index of each stage, parallel to stages().
  int GroupOf(const Stage* stage) const;

  Stage* FindStage(std::string_view name) const;

  /// Sets the clock every stage reads; the executor calls it before Start.
  void SetClock(const Clock* clock);

 private:
  Graph() = default;
  void Build(std::vector<Diagnostic>& diagnostics, const Catalog& catalog);
  void Connect();
  /// Fills `params[s.type_param]` with the types of the ports `s` reads (publish and
  /// record entries). False when one of them does not exist (yet).
  bool InferPortTypes(const StageConfig& s, YAML::Node& params) const;
  /// StageConfig::tap_types: connects the outputs `s` taps (graph_config.h).
  void TapOutputs(StageConfig& s, YAML::Node& params);
  /// Cycles through queue inputs among the accepted `connections` (a rejected one is
  /// reported already and wires nothing).
  void CheckCycles(const std::vector<const ConnectionConfig*>& connections,
                   const std::set<std::string>& latest_inputs,
                   std::vector<Diagnostic>& diagnostics);
  void Order();

  GraphConfig config_;
  std::vector<std::unique_ptr<Stage>> owned_;  // file order
  std::vector<Stage*> order_;
  std::vector<std::unique_ptr<EdgeBase>> edges_;
  std::vector<StageGroup> groups_;
  std::vector<int> group_of_;  // parallel to owned_
};

}  // namespace vtp
