#pragma once
/// @file
/// The visitors that read parameters from YAML and describe them for `vtpipe stages`.

#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pipeline/params.h"

namespace vtp {

/// A position in a graph file, 1-based; line 0 when unknown (a --set override).
struct SourcePosition {
  int line = 0;
  int column = 0;
};

SourcePosition PositionOf(const YAML::Node& node);

/// A parameter that could not be read or failed validation.
struct ParamProblem {
  std::string field;
  std::string message;
  SourcePosition position;
};

/// Lists name, type, default, unit, doc and rules of each parameter.
class ParamDescriber {
 public:
  struct Entry {
    std::string name, type, default_value, unit, doc;
    bool required = false;
    std::vector<std::string> rules;  ///< e.g. "> 0 m", "one of: a, b"
  };
  template <class T>
  ParamRules<T> operator()(std::string_view name, T& field, std::string_view doc,
                           ParamFlag flag = ParamFlag::kOptional) {
    entries.push_back({std::string(name),
                       std::string(ParamTypeName<T>()),
                       FormatParam(field),
                       std::string(UnitFromName(name)),
                       std::string(doc),
                       flag == ParamFlag::kRequired,
                       {}});
    return ParamRules<T>(name, field, &rules_);
  }
  /// Fills each entry's rules from what Visit attached; call after Visit.
  void CollectRules();
  std::vector<Entry> entries;

 private:
  std::vector<ParamRule> rules_;
};

/// Reads parameters from a YAML map, collecting every problem instead of stopping at
/// the first: missing required values, wrong types, unknown keys.
class YamlParamReader {
 public:
  YamlParamReader(const YAML::Node& node, std::vector<ParamProblem>& problems);

  template <class T>
  ParamRules<T> operator()(std::string_view name, T& field, std::string_view doc,
                           ParamFlag flag = ParamFlag::kOptional) {
    Read(name, field, doc, flag);
    return ParamRules<T>(name, field, &rules_);
  }

  /// Every key of the map that no parameter claimed is a problem.
  void ReportUnknownKeys();
  /// Checks the rules Visit attached, now that every field has its value, and adds each
  /// broken one at its field's position. Fields that could not be read are skipped (their
  /// problem is already there).
  void CheckRules();
  /// Adds a fault (from Check or a constructor) at its field's position.
  void Fault(const ParamFault& fault);
  /// Where `field` is set in the file, or where the map is when it is not.
  SourcePosition PositionOf(const std::string& field) const;

 private:
  template <class T>
  void Read(std::string_view name, T& field, std::string_view doc, ParamFlag flag) {
    known_.emplace_back(name);
    const bool present = is_map_ && node_[std::string(name)].IsDefined();
    if (!present) {
      if (flag == ParamFlag::kRequired && (is_map_ || absent_)) {
        Problem(name,
                "missing required parameter '" + std::string(name) + "' (" + std::string(doc) + ")",
                vtp::PositionOf(node_));
      }
      return;
    }
    const YAML::Node value = node_[std::string(name)];
    if (value.IsNull()) {
      Problem(name,
              "parameter '" + std::string(name) + "' has no value (expects " + Article<T>() + ")",
              vtp::PositionOf(value));
      return;
    }
    if constexpr (IsParamList<T>::value) {
      ReadList(name, value, field);
    } else {
      if (!value.IsScalar()) {
        Problem(name,
                "parameter '" + std::string(name) + "' expects " + Article<T>() + ", got a " +
                    (value.IsMap() ? "map" : "sequence"),
                vtp::PositionOf(value));
        return;
      }
      std::string error;
      if (!Convert(value.Scalar(), field, error)) {
        Problem(name,
                "parameter '" + std::string(name) + "' expects " + Article<T>() + ", got '" +
                    value.Scalar() + "'" + error,
                vtp::PositionOf(value));
      }
    }
  }

  template <class T>
  static std::string Article() {
    if constexpr (std::is_same_v<T, bool>) {
      return "a bool (true or false)";
    } else if constexpr (std::is_integral_v<T>) {
      return "an integer";
    } else if constexpr (std::is_floating_point_v<T>) {
      return "a number";
    } else {
      return "a string";
    }
  }

  /// A YAML sequence of scalars (a lone scalar reads as a list of one).
  template <class E>
  void ReadList(std::string_view name, const YAML::Node& value, std::vector<E>& field) {
    if (value.IsMap()) {
      Problem(name, "parameter '" + std::string(name) + "' expects a list of " + Article<E>(),
              vtp::PositionOf(value));
      return;
    }
    std::vector<E> items;
    const auto read_one = [&](const YAML::Node& item) {
      E e{};
      std::string error;
      if (!item.IsScalar() || !Convert(item.Scalar(), e, error)) {
        Problem(name,
                "parameter '" + std::string(name) + "': each item must be " + Article<E>() +
                    (item.IsScalar() ? ", got '" + item.Scalar() + "'" : std::string()) + error,
                vtp::PositionOf(item));
        return false;
      }
      items.push_back(std::move(e));
      return true;
    };
    if (value.IsScalar()) {
      if (!read_one(value)) return;
    } else {
      for (const YAML::Node& item : value) {
        if (!read_one(item)) return;
      }
    }
    field = std::move(items);
  }

  static bool Convert(const std::string& text, bool& out, std::string& error);
  static bool Convert(const std::string& text, std::string& out, std::string& error);
  static bool Convert(const std::string& text, double& out, std::string& error);
  template <class T>
  requires std::is_integral_v<T>
  static bool Convert(const std::string& text, T& out, std::string& error) {
    long long v = 0;
    const char* begin = text.data();
    const char* end = text.data() + text.size();
    if (begin != end && *begin == '+') ++begin;
    const auto result = std::from_chars(begin, end, v);
    if (result.ec != std::errc() || result.ptr != end) return false;
    if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
        (v > 0 && static_cast<unsigned long long>(v) >
                      static_cast<unsigned long long>(std::numeric_limits<T>::max()))) {
      error = " (out of range for this integer)";
      return false;
    }
    out = static_cast<T>(v);
    return true;
  }

  void Problem(std::string_view field, std::string message, SourcePosition position);

  YAML::Node node_;
  bool is_map_ = false;
  bool absent_ = false;  // no params at all (missing, or `params:` with nothing)
  std::vector<ParamProblem>& problems_;
  std::vector<std::string> known_;
  std::vector<std::string> unread_;  // fields with a problem already (no rule checks)
  std::vector<ParamRule> rules_;
};

}  // namespace vtp
