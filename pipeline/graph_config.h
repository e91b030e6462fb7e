#pragma once
/// @file
/// The graph file (docs/design.md) parsed into a GraphConfig. This layer checks the file's
/// structure; graph.h checks it against the catalog. Both report every problem at once.

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pipeline/config_error.h"
#include "pipeline/edge.h"
#include "pipeline/param_visitors.h"

namespace vtp {

/// realtime: the steady clock; simulated: deterministic lockstep in one thread; replay:
/// lockstep too, with time taken from a recording (the Replay source).
enum class ClockMode { kRealtime, kSimulated, kReplay };
/// How a group's thread waits when it has nothing to do (docs/runtime.md): `poll` sleeps a
/// fixed period without ever parking on the group's event count, so producers never wake
/// it (for consumers that need no low latency, such as the live view).
enum class WaitStrategy { kSpin, kSpinThenPark, kPark, kPoll };

std::string_view ClockModeName(ClockMode mode);
std::string_view WaitStrategyName(WaitStrategy wait);

inline constexpr std::string_view kDefaultGroup = "main";

struct GroupConfig {
  std::string name;
  int cpu = -1;  // -1: not pinned
  WaitStrategy wait = WaitStrategy::kSpinThenPark;
  SourcePosition position;
  int priority = 0;          // 1..99: the thread runs SCHED_FIFO at it; 0: the default policy
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE), for the whole process
};

struct PortRef {
  std::string stage;
  std::string port;
  SourcePosition position;
  std::string ToString() const { return stage + "." + port; }
};

struct StageConfig {
  std::string name;
  std::string kind;
  std::string group;  // kDefaultGroup when the file names none
  YAML::Node params;
  std::vector<std::string> overrides;  // the --set arguments that changed params, in order
  SourcePosition position;
  SourcePosition kind_position;
  SourcePosition group_position;
  /// Stages made from sections (graph_section.h: `publish:`, `record:`) read ports whose
  /// types the loader fills in: param `type_param` becomes the in-process type name of the one
  /// port (a scalar) or of each port (a list, `type_param_is_list`).
  std::vector<PortRef> type_sources;
  std::string type_param;
  bool type_param_is_list = false;
  /// A stage that reads every output of the graph of a type `tap_types` accepts (the
  /// `view:` section without a list of streams): before making it, the loader connects
  /// each such output of the stages made before it with `tap_capacity` and
  /// `tap_overflow`, appends "stage.port" to the list param `tap_param`, and adds the port
  /// to type_sources. Empty when the stage taps nothing.
  std::function<bool(std::string_view type)> tap_types;
  std::string tap_param;
  std::size_t tap_capacity = 16;
  Overflow tap_overflow = Overflow::kDropOldest;
};

struct ConnectionConfig {
  PortRef from;
  PortRef to;
  std::size_t capacity = 64;
  Overflow overflow = Overflow::kBlock;
  bool overflow_set = false;  // false: the default for the input's mode applies
  SourcePosition position;
};

struct GraphConfig {
  std::string file;  // as given, for messages
  std::string name;
  ClockMode clock = ClockMode::kRealtime;
  std::vector<GroupConfig> groups;
  std::vector<StageConfig> stages;
  std::vector<ConnectionConfig> connections;

  const StageConfig* FindStage(std::string_view name) const;
  const GroupConfig* FindGroup(std::string_view name) const;
};

struct GraphSection;

/// Parses graph text; `file` labels messages. Problems are appended to `diagnostics`;
/// what could be parsed is returned regardless, so later checks still run. `sections`
/// are the top-level sections besides the runtime's own (the catalog's, e.g. publish:),
/// expanded in their order after the stages and connections.
GraphConfig ParseGraphConfig(const std::string& text, const std::string& file,
                             std::vector<Diagnostic>& diagnostics,
                             const std::vector<GraphSection>* sections = nullptr);

/// Applies `stage.param=value` overrides (the value parsed as YAML) to the parameters.
void ApplyOverrides(GraphConfig& config, const std::vector<std::string>& overrides,
                    std::vector<Diagnostic>& diagnostics);

}  // namespace vtp
