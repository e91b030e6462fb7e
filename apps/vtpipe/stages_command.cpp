// `vtpipe stages [--json]`: every kind with its ports and parameters, from the catalog.
#include <iostream>

#include "apps/vtpipe/commands.h"
#include "pipeline/stats_report.h"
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
      std::cout << "    " << p.name << ": " << p.type << " = "
                << (p.required ? "(required)" : p.default_value)
                << (p.unit.empty() ? "" : " [" + p.unit + "]") << "  " << p.doc << "\n";
    }
    std::cout << "\n";
  }
}

void PrintJson(const Catalog& catalog) {
  std::cout << "[";
  bool first_kind = true;
  for (const KindInfo& k : catalog.kinds()) {
    std::cout << (first_kind ? "" : ",") << "\n {\"kind\":" << JsonString(k.kind)
              << ",\"doc\":" << JsonString(k.doc)
              << ",\"source\":" << (k.is_source ? "true" : "false") << ",\"ports\":[";
    bool first = true;
    for (const PortInfo& p : k.ports) {
      std::cout << (first ? "" : ",") << "{\"name\":" << JsonString(p.name)
                << ",\"type\":" << JsonString(p.type)
                << ",\"direction\":" << (p.is_input ? "\"in\"" : "\"out\"");
      if (p.is_input) {
        std::cout << ",\"mode\":" << (p.mode == InputMode::kLatest ? "\"latest\"" : "\"queue\"")
                  << ",\"optional\":" << (p.optional ? "true" : "false");
      }
      std::cout << "}";
      first = false;
    }
    std::cout << "],\"params\":[";
    first = true;
    for (const ParamInfo& p : k.params) {
      std::cout << (first ? "" : ",") << "{\"name\":" << JsonString(p.name)
                << ",\"type\":" << JsonString(p.type)
                << ",\"default\":" << JsonString(p.default_value)
                << ",\"unit\":" << JsonString(p.unit) << ",\"doc\":" << JsonString(p.doc)
                << ",\"required\":" << (p.required ? "true" : "false") << "}";
      first = false;
    }
    std::cout << "]}";
    first_kind = false;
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
