#pragma once
/// @file
/// Graph file sections that stage libraries define. A section is a top-level key of the
/// graph file (`publish:`, `record:`, ...) that expands into ordinary stages and
/// connections before the graph is built, so a stage library can offer a short form for
/// a common wiring without the runtime knowing its stage kinds. A library registers its
/// sections with the catalog (Catalog::AddSection), next to its stage kinds.

#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pipeline/config_error.h"
#include "pipeline/graph_config.h"
#include "pipeline/param_visitors.h"

namespace vtp {

/// Collects problems with the file name filled in.
class GraphReporter {
 public:
  GraphReporter(const std::string& file, std::vector<Diagnostic>& out) : file_(file), out_(out) {}
  void At(SourcePosition p, std::string message, std::string stage = "") {
    out_.push_back({file_, p.line, p.column, std::move(stage), std::move(message)});
  }
  void At(const YAML::Node& node, std::string message, std::string stage = "") {
    At(PositionOf(node), std::move(message), std::move(stage));
  }

 private:
  const std::string& file_;
  std::vector<Diagnostic>& out_;
};

/// What a section's expansion works with: the graph parsed so far (every stage and
/// connection of the file, and the sections before it) and the loader's own rules for
/// the pieces a section shares with `connections:`.
class SectionContext {
 public:
  SectionContext(GraphConfig& config, GraphReporter& report) : config_(config), report_(report) {}

  GraphConfig& config() { return config_; }
  /// Reports a problem at `node` (about stage `stage`, if any).
  void Problem(const YAML::Node& node, std::string message, std::string stage = "") {
    report_.At(node, std::move(message), std::move(stage));
  }
  /// The scalar `node` in `out`; false when it is not a scalar.
  static bool Scalar(const YAML::Node& node, std::string& out);
  /// "stage.port" → `out`; reports and returns false otherwise (`what` names the key).
  bool PortRef(const YAML::Node& node, vtp::PortRef& out, std::string_view what);
  /// The entry's `capacity` and `overflow` keys, as on a connection.
  void EdgeOptions(const YAML::Node& entry, ConnectionConfig& c);
  /// The entry's `group`, else `fallback`, which is made (parked, unpinned) when the
  /// file does not define it. `position` is where the group is named.
  std::string Group(const YAML::Node& entry, std::string_view fallback, SourcePosition& position);
  /// The entry's keys other than `consumed`, as the made stage's params; `renames` maps
  /// a section key to the parameter it sets. The nodes keep their positions, so a bad
  /// value is reported where it is written.
  static YAML::Node PassThroughParams(
      const YAML::Node& entry, std::initializer_list<std::string_view> consumed,
      std::initializer_list<std::pair<std::string_view, std::string_view>> renames = {});

 private:
  GraphConfig& config_;
  GraphReporter& report_;
};

struct GraphSection {
  std::string key;  ///< the top-level key, e.g. "publish"
  std::string doc;  ///< one line for `vtpipe stages`
  /// Appends the stages and connections that `node` (the section's value) stands for.
  std::function<void(const YAML::Node& node, SectionContext& context)> expand;
};

}  // namespace vtp
