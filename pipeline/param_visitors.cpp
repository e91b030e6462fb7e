#include "pipeline/param_visitors.h"

#include <algorithm>
#include <optional>

#include "pipeline/config_error.h"

namespace vtp {

SourcePosition PositionOf(const YAML::Node& node) {
  if (!node.IsDefined()) return {};
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return {};
  return {mark.line + 1, mark.column + 1};
}

YamlParamReader::YamlParamReader(const YAML::Node& node, std::vector<ParamProblem>& problems)
    : node_(node), problems_(problems) {
  if (!node.IsDefined() || node.IsNull()) {
    absent_ = true;
    return;
  }
  if (node.IsMap()) {
    is_map_ = true;
  } else {
    Problem("", "params must be a map of name: value", vtp::PositionOf(node));
  }
}

void YamlParamReader::Problem(std::string_view field, std::string message,
                              SourcePosition position) {
  problems_.push_back({std::string(field), std::move(message), position});
  unread_.emplace_back(field);
}

void YamlParamReader::CheckRules() {
  for (const ParamRule& rule : rules_) {
    if (std::find(unread_.begin(), unread_.end(), rule.field) != unread_.end()) continue;
    if (std::optional<std::string> broken = rule.check()) {
      problems_.push_back({rule.field, std::move(*broken), PositionOf(rule.field)});
    }
  }
}

void YamlParamReader::Fault(const ParamFault& fault) {
  problems_.push_back({fault.field, fault.message, PositionOf(fault.field)});
}

void ParamDescriber::CollectRules() {
  for (Entry& e : entries) {
    e.rules.clear();
    for (const ParamRule& rule : rules_) {
      if (rule.field == e.name) e.rules.push_back(rule.text);
    }
  }
}

void YamlParamReader::ReportUnknownKeys() {
  if (!is_map_) return;
  std::string known;
  for (const std::string& k : known_) known += (known.empty() ? "" : ", ") + k;
  if (known.empty()) known = "none";
  std::vector<std::string> seen;
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
      Problem(key, "parameter '" + key + "' is set twice", vtp::PositionOf(entry.first));
      continue;
    }
    seen.push_back(key);
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
      Problem(key, "unknown parameter '" + key + "' (parameters: " + known + ")",
              vtp::PositionOf(entry.first));
    }
  }
}

SourcePosition YamlParamReader::PositionOf(const std::string& field) const {
  if (is_map_ && !field.empty()) {
    const YAML::Node value = node_[field];
    if (value.IsDefined()) return vtp::PositionOf(value);
  }
  return vtp::PositionOf(node_);
}

bool YamlParamReader::Convert(const std::string& text, bool& out, std::string&) {
  if (text == "true" || text == "True" || text == "TRUE") {
    out = true;
    return true;
  }
  if (text == "false" || text == "False" || text == "FALSE") {
    out = false;
    return true;
  }
  return false;
}

bool YamlParamReader::Convert(const std::string& text, std::string& out, std::string&) {
  out = text;
  return true;
}

bool YamlParamReader::Convert(const std::string& text, double& out, std::string& error) {
  double v = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, v);
  if (result.ec != std::errc() || result.ptr != end) return false;
  if (!std::isfinite(v)) {
    error = " (must be finite)";
    return false;
  }
  out = v;
  return true;
}

}  // namespace vtp
