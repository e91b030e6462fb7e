#pragma once
/// @file
/// Configuration errors: thrown at load time, never at run time.

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vtp {

/// A bad parameter or configuration value. `field` names the parameter (empty when the
/// error is about the whole stage); the message says the value and the rule broken.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string field, const std::string& message)
      : std::runtime_error(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Throws ConfigError "field = value: rule" when `ok` is false.
template <class V>
void Require(bool ok, const std::string& field, const V& value, const std::string& rule) {
  if (ok) return;
  std::ostringstream out;
  out << field << " = " << value << ": " << rule;
  throw ConfigError(field, out.str());
}

/// One problem found in a graph file, with where it is.
struct Diagnostic {
  std::string file;
  int line = 0;       // 1-based; 0 when unknown
  int column = 0;     // 1-based; 0 when unknown
  std::string stage;  // the stage it concerns, or empty
  std::string message;

  /// "file:line:col: stage 'x': message"
  std::string ToString() const;
};

/// Every problem found while loading a graph, reported at once.
class GraphError : public std::runtime_error {
 public:
  explicit GraphError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace vtp
