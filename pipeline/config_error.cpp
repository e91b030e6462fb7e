#include "pipeline/config_error.h"

namespace vtp {

std::string Diagnostic::ToString() const {
  std::ostringstream out;
  out << (file.empty() ? std::string("<graph>") : file);
  if (line > 0) out << ':' << line << ':' << column;
  out << ": ";
  if (!stage.empty()) out << "stage '" << stage << "': ";
  out << message;
  return out.str();
}

namespace {
std::string Summary(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) out += d.ToString() + "\n";
  out += std::to_string(diagnostics.size()) + (diagnostics.size() == 1 ? " problem" : " problems") +
         " in the graph";
  return out;
}
}  // namespace

GraphError::GraphError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(Summary(diagnostics)), diagnostics_(std::move(diagnostics)) {}

}  // namespace vtp
