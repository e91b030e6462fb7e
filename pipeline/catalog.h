#pragma once
/// @file
/// The catalog: stage kind name → factory, with the ports and parameters of each kind.
///
/// It is one explicit list (see stages/builtin_catalog.cpp), never filled by static
/// initialisers. A stage type S (derived from StageOf<S>) registers with Add<S>() when it
/// has
///   static constexpr std::string_view kKind, kDoc;
///   using Params = SParams;          // with Visit, its rules, maybe Check (pipeline/params.h)
///   explicit S(const Params&);       // cheap: files are opened in Start()
/// and, when its ports depend on its parameters, static constexpr bool kDynamicPorts = true.
/// Every problem of a stage's parameters is reported at once, each at its place in the file.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pipeline/config_error.h"
#include "pipeline/graph_section.h"
#include "pipeline/param_visitors.h"
#include "pipeline/stage.h"

namespace vtp {

struct ParamInfo {
  std::string name;
  std::string type;
  std::string default_value;  // as YAML would spell it
  std::string unit;
  std::string doc;
  bool required = false;
  std::vector<std::string> rules;  ///< what a value must be, e.g. "> 0 m" (params.h)
};

struct PortInfo {
  std::string name;
  std::string type;
  bool is_input = false;
  InputMode mode = InputMode::kQueue;
  bool optional = false;
};

struct KindInfo {
  using Factory =
      std::function<std::unique_ptr<Stage>(const YAML::Node& params, std::vector<ParamProblem>&)>;

  std::string kind;
  std::string doc;
  bool is_source = false;
  /// The stage makes its ports from its parameters (S::kDynamicPorts): `ports` are
  /// those of the default parameters, so connections to a misconfigured instance are
  /// not checked against them.
  bool dynamic_ports = false;
  std::vector<ParamInfo> params;
  std::vector<PortInfo> ports;
  /// Reads and validates the parameters, then constructs; on any problem appends it
  /// (with its position in the graph file) and returns nullptr.
  Factory make;
};

class Catalog {
 public:
  template <class S>
  void Add();

  /// The kind, or nullptr.
  const KindInfo* Find(std::string_view kind) const;
  const std::vector<KindInfo>& kinds() const { return kinds_; }

  /// Known kind names closest to `kind`, for "did you mean" hints.
  std::string Suggest(std::string_view kind) const;

  /// A top-level graph file section a stage library defines (graph_section.h); sections
  /// expand in the order they were added. A key used twice (or one of the runtime's
  /// own: name, clock, groups, stages, connections) is a programming error.
  void AddSection(GraphSection section);
  const std::vector<GraphSection>& sections() const { return sections_; }

 private:
  void AddKind(KindInfo info);
  std::vector<KindInfo> kinds_;
  std::vector<GraphSection> sections_;
};

/// Ports of a constructed stage, as the catalog lists them.
std::vector<PortInfo> DescribePorts(const Stage& stage);

template <class S>
void Catalog::Add() {
  using Params = typename S::Params;
  KindInfo info;
  info.kind = std::string(S::kKind);
  info.doc = std::string(S::kDoc);
  Params defaults;
  ParamDescriber describer;
  defaults.Visit(describer);
  describer.CollectRules();
  for (ParamDescriber::Entry& e : describer.entries) {
    info.params.push_back({std::move(e.name), std::move(e.type), std::move(e.default_value),
                           std::move(e.unit), std::move(e.doc), e.required, std::move(e.rules)});
  }
  const S prototype(defaults);
  info.is_source = prototype.is_source();
  if constexpr (requires { S::kDynamicPorts; }) info.dynamic_ports = S::kDynamicPorts;
  info.ports = DescribePorts(prototype);
  info.make = [](const YAML::Node& node,
                 std::vector<ParamProblem>& problems) -> std::unique_ptr<Stage> {
    Params params;
    YamlParamReader reader(node, problems);
    const std::size_t before = problems.size();
    params.Visit(reader);
    reader.ReportUnknownKeys();
    reader.CheckRules();
    if constexpr (requires(const Params& p, ParamCheck& c) { p.Check(c); }) {
      ParamCheck check;
      params.Check(check);
      for (const ParamFault& f : check.faults) reader.Fault(f);
    }
    if (problems.size() > before) return nullptr;
    try {
      static_assert(
          !requires(const Params& p) { p.Validate(); },
          "parameter rules live in Visit and Check (pipeline/params.h), not Validate");
      return std::make_unique<S>(params);
    } catch (const ConfigError& e) {
      reader.Fault({e.field(), e.what()});
      return nullptr;
    }
  };
  AddKind(std::move(info));
}

}  // namespace vtp
