#pragma once
/// @file
/// Parameter structs and their visitors.
///
/// A stage's parameters are one struct with
///   template <class V> void Visit(V& v) { v("rate_hz", rate_hz, "doc"); ... }
///   void Validate() const;   // throws ConfigError naming field, value and rule
/// Every tool that needs the parameters (YAML reader, `vtpipe stages`, --set) is a
/// visitor, so names, types, defaults and docs have one source. A fourth argument
/// `kRequired` marks a parameter the graph must set. Units come from the name's suffix
/// (`pitch_m` is in metres), as DESIGN §7 asks names to carry them.

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace vtp {

/// Marks a parameter that has no usable default.
enum class ParamFlag { kOptional, kRequired };
inline constexpr ParamFlag kRequired = ParamFlag::kRequired;

/// The parameter types a stage may use, as shown by `vtpipe stages`.
template <class T>
constexpr std::string_view ParamTypeName() {
  if constexpr (std::is_same_v<T, bool>) {
    return "bool";
  } else if constexpr (std::is_integral_v<T>) {
    return "int";
  } else if constexpr (std::is_floating_point_v<T>) {
    return "double";
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    return "list of string";
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    return "list of double";
  } else {
    static_assert(std::is_same_v<T, std::string>,
                  "parameters are bool, integers, doubles, strings or lists of strings or doubles");
    return "string";
  }
}

/// The unit a parameter's name carries in its suffix, or "" (dimensionless).
std::string_view UnitFromName(std::string_view name);

/// A struct with no parameters, for stages that need none.
struct NoParams {
  template <class V>
  void Visit(V&) {}
  void Validate() const {}
};

}  // namespace vtp
