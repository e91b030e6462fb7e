// `vtpipe stages [--json]`: every kind with its ports and parameters, from the catalog.
#include <iostream>
#include <utility>

#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/json_output.h"
#include "stages/builtin_catalog.h"

namespace vtp::cli {

namespace {

std::string PortMode(const PortInfo& p) {
  if (!p.is_input) return "out";
  std::string mode = p.mode == InputMode::kLatest ? "in, latest" : "in, queue";
  return p.optional ? mode + ", optional" : mode;
}

void PrintText(const Catalog& catalog) {
  for (const KindInfo& k : catalog.kinds()) {
    std::cout << k.kind << (k.is_source ? " (source)" : "") << "\n  " << k.doc << "\n  ports:\n";
    for (const PortInfo& p : k.ports) {
      std::cout << "    " << p.name << ": " << p.type << " (" << PortMode(p) << ")\n";
    }
    std::cout << "  params:\n";
    for (const ParamInfo& p : k.params) {
      std::string rules;
      for (const std::string& r : p.rules) rules += (rules.empty() ? "" : ", ") + r;
      std::cout << "    " << p.name << ": " << p.type << " = "
                << (p.required ? "(required)" : p.default_value)
                << (p.unit.empty() ? "" : " [" + p.unit + "]") << "  " << p.doc
                << (rules.empty() ? "" : " (must be " + rules + ")") << "\n";
    }
    std::cout << "\n";
  }
  std::cout << "graph file sections:\n";
  for (const GraphSection& s : catalog.sections()) {
    std::cout << "  " << s.key << ": " << s.doc << "\n";
  }
}

void PrintJson(const Catalog& catalog) {
  Json kinds = Json::array();
  for (const KindInfo& k : catalog.kinds()) {
    Json ports = Json::array();
    for (const PortInfo& p : k.ports) {
      Json port = {{"name", p.name}, {"type", p.type}, {"direction", p.is_input ? "in" : "out"}};
      if (p.is_input) {
        port["mode"] = p.mode == InputMode::kLatest ? "latest" : "queue";
        port["optional"] = p.optional;
      }
      ports.push_back(std::move(port));
    }
    Json params = Json::array();
    for (const ParamInfo& p : k.params) {
      params.push_back({{"name", p.name},
                        {"type", p.type},
                        {"default", p.default_value},
                        {"unit", p.unit},
                        {"doc", p.doc},
                        {"required", p.required},
                        {"rules", p.rules}});
    }
    kinds.push_back({{"kind", k.kind},
                     {"doc", k.doc},
                     {"source", k.is_source},
                     {"ports", std::move(ports)},
                     {"params", std::move(params)}});
  }
  // One kind a line, as before: `[`, the kinds, `]`.
  std::cout << "[";
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    std::cout << (i ? "," : "") << "\n "
              << kinds[i].dump(-1, ' ', false, Json::error_handler_t::replace);
  }
  std::cout << "\n]\n";
}

}  // namespace

int Stages(bool json) {
  if (json) {
    PrintJson(BuiltinCatalog());
  } else {
    PrintText(BuiltinCatalog());
  }
  return kExitOk;
}

}  // namespace vtp::cli
