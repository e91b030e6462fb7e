#pragma once
/// @file
/// Parameter structs, their rules and their visitors.
///
/// A stage's parameters are one struct whose Visit names each field once, with its doc
/// and its rules:
///   template <class V> void Visit(V& v) {
///     v("rate_hz", rate_hz, "frames per second").Positive();
///     v("over_force_n", over_force_n, "F_H").Finite().AboveField(touch_force_n, "touch_force_n");
///   }
/// and, only for rules that involve several fields in ways the rules below cannot say,
///   void Check(ParamCheck& c) const { c.Require(ok, "field", value, "rule"); }
/// (a struct nested in another, whose Visit calls the child's Visit, gets the child's
/// rules with it; a child's Check is the parent's Check to call).
/// Every tool that needs the parameters (the YAML reader, `vtpipe stages`, --set,
/// ValidateParams) is a visitor, so names, types, defaults, docs and rules have one
/// source. Rules are checked once every field has its value, and every broken rule is
/// reported, not just the first. A fourth argument `kRequired` marks a parameter the
/// graph must set. Units come from the name's suffix (`pitch_m` is in metres): SI units
/// in every name (docs/design.md).

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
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

template <class T>
struct IsParamList : std::false_type {};
template <class E>
struct IsParamList<std::vector<E>> : std::true_type {};

/// Formats a value as YAML would spell it.
template <class T>
std::string FormatParam(const T& value) {
  if constexpr (IsParamList<T>::value) {
    std::string out = "[";
    for (const auto& e : value) out += (out.size() > 1 ? ", " : "") + FormatParam(e);
    return out + "]";
  } else if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_arithmetic_v<T>) {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
  } else {
    return "\"" + std::string(value) + "\"";
  }
}

/// One rule of one parameter. `check` reads the fields by reference when called, after
/// every field has its value, and returns the broken rule's message ("gate_m = -1: must
/// be finite and > 0 m") or nothing.
struct ParamRule {
  std::string field;
  std::string text;  ///< the rule as `vtpipe stages` shows it, e.g. "> 0 m"
  std::function<std::optional<std::string>()> check;
};

/// The rules attached to one field in Visit: `v("gate_m", gate_m, doc).Positive()`. Each
/// adds a ParamRule to the visitor's list (or nowhere, for a visitor that has none).
/// Comparisons of floating-point fields also require them to be finite. Bounds are
/// copied; a bound that is another field (…Field) is read when the rule is checked.
template <class T>
class ParamRules {
 public:
  ParamRules(std::string_view name, const T& field, std::vector<ParamRule>* sink)
      : name_(name), field_(&field), sink_(sink) {}

  ParamRules& Positive() {
    return Compare(T{}, "> ", [](const T& a, const T& b) { return a > b; });
  }
  ParamRules& NonNegative() {
    return Compare(T{}, ">= ", [](const T& a, const T& b) { return a >= b; });
  }
  ParamRules& Above(T bound) {
    return Compare(bound, "> ", [](const T& a, const T& b) { return a > b; });
  }
  ParamRules& AtLeast(T bound) {
    return Compare(bound, ">= ", [](const T& a, const T& b) { return a >= b; });
  }
  ParamRules& Below(T bound) {
    return Compare(bound, "< ", [](const T& a, const T& b) { return a < b; });
  }
  ParamRules& AtMost(T bound) {
    return Compare(bound, "<= ", [](const T& a, const T& b) { return a <= b; });
  }
  /// lo <= value <= hi.
  ParamRules& InRange(T lo, T hi) {
    const T* f = field_;
    return Add("in [" + FormatParam(lo) + ", " + FormatParam(hi) + "]" + UnitSuffix(),
               [f, lo, hi] { return Finite(*f) && *f >= lo && *f <= hi; });
  }
  ParamRules& Finite() {
    const T* f = field_;
    return Add("finite", [f] { return Finite(*f); });
  }
  /// Greater than another field of the same struct (read when checked).
  ParamRules& AboveField(const T& other, std::string_view other_name) {
    return CompareField(other, other_name, "> ", [](const T& a, const T& b) { return a > b; });
  }
  ParamRules& AtLeastField(const T& other, std::string_view other_name) {
    return CompareField(other, other_name, ">= ", [](const T& a, const T& b) { return a >= b; });
  }
  ParamRules& BelowField(const T& other, std::string_view other_name) {
    return CompareField(other, other_name, "< ", [](const T& a, const T& b) { return a < b; });
  }
  ParamRules& AtMostField(const T& other, std::string_view other_name) {
    return CompareField(other, other_name, "<= ", [](const T& a, const T& b) { return a <= b; });
  }
  ParamRules& AboveField(const T&&, std::string_view) = delete;
  ParamRules& AtLeastField(const T&&, std::string_view) = delete;
  ParamRules& BelowField(const T&&, std::string_view) = delete;
  ParamRules& AtMostField(const T&&, std::string_view) = delete;
  /// One of the listed values (strings).
  ParamRules& OneOf(std::initializer_list<std::string_view> allowed) {
    std::vector<std::string> values(allowed.begin(), allowed.end());
    std::string list;
    for (const std::string& a : values) list += (list.empty() ? "" : ", ") + a;
    const T* f = field_;
    return Add("one of: " + list, [f, values] {
      for (const std::string& a : values) {
        if (*f == a) return true;
      }
      return false;
    });
  }
  /// A non-empty string or list.
  ParamRules& NotEmpty() {
    const T* f = field_;
    return Add("not empty", [f] { return !f->empty(); });
  }
  /// A power of two (integers).
  ParamRules& PowerOfTwo() {
    const T* f = field_;
    return Add("a power of two", [f] { return *f > 0 && (*f & (*f - 1)) == 0; });
  }
  /// Any other rule of this one field: `ok(value)` must hold; `text` says what it asks
  /// ("must be " is put in front of it).
  template <class Predicate>
  ParamRules& Satisfies(std::string text, Predicate ok) {
    const T* f = field_;
    return Add(std::move(text), [f, ok] { return static_cast<bool>(ok(*f)); });
  }

 private:
  static bool Finite(const T& v) {
    if constexpr (std::is_floating_point_v<T>) {
      return std::isfinite(v);
    } else {
      (void)v;
      return true;
    }
  }
  std::string UnitSuffix() const {
    const std::string_view unit = UnitFromName(name_);
    return unit.empty() ? std::string() : " " + std::string(unit);
  }
  std::string FinitePrefix() const { return std::is_floating_point_v<T> ? "finite and " : ""; }
  template <class Op>
  ParamRules& Compare(T bound, std::string_view op, Op compare) {
    const T* f = field_;
    return Add(FinitePrefix() + std::string(op) + FormatParam(bound) + UnitSuffix(),
               [f, bound, compare] { return Finite(*f) && compare(*f, bound); });
  }
  template <class Op>
  ParamRules& CompareField(const T& other, std::string_view other_name, std::string_view op,
                           Op compare) {
    const T* f = field_;
    const T* o = &other;
    const std::string text = FinitePrefix() + std::string(op) + std::string(other_name);
    if (sink_ == nullptr) return *this;
    sink_->push_back(
        {name_, text, [name = name_, f, o, text, compare]() -> std::optional<std::string> {
           if (Finite(*f) && compare(*f, *o)) return std::nullopt;
           return name + " = " + FormatParam(*f) + ": must be " + text + " (" + FormatParam(*o) +
                  ")";
         }});
    return *this;
  }
  template <class Ok>
  ParamRules& Add(std::string text, Ok ok) {
    if (sink_ == nullptr) return *this;
    const T* f = field_;
    sink_->push_back({name_, text, [name = name_, f, ok, text]() -> std::optional<std::string> {
                        if (ok()) return std::nullopt;
                        return name + " = " + FormatParam(*f) + ": must be " + text;
                      }});
    return *this;
  }

  std::string name_;
  const T* field_;
  std::vector<ParamRule>* sink_;
};

/// A problem with one parameter, without its place in the file (the reader adds it).
struct ParamFault {
  std::string field;
  std::string message;
};

/// For a struct's Check: rules over several fields that the per-field rules cannot say.
/// Require collects; it never throws.
class ParamCheck {
 public:
  template <class V>
  void Require(bool ok, std::string_view field, const V& value, std::string_view rule) {
    if (ok) return;
    faults.push_back({std::string(field),
                      std::string(field) + " = " + FormatParam(value) + ": " + std::string(rule)});
  }
  /// Runs `parse`, a parser that throws ConfigError at its first fault, and keeps that
  /// fault (its field, its message). True when it parsed.
  bool Parses(const std::function<void()>& parse);
  std::vector<ParamFault> faults;
};

/// Checks the rules of a struct that has its values (ValidateParams).
class ParamChecker {
 public:
  template <class T>
  ParamRules<T> operator()(std::string_view name, T& field, std::string_view,
                           ParamFlag = ParamFlag::kOptional) {
    return ParamRules<T>(name, field, &rules_);
  }
  /// Every broken rule, in Visit order.
  std::vector<ParamFault> Check() const;

 private:
  std::vector<ParamRule> rules_;
};

/// Every broken rule of `params`: its fields' rules in Visit order, then its Check.
template <class P>
std::vector<ParamFault> ParamFaults(const P& params) {
  P copy = params;  // Visit takes the fields by reference; the rules read the copy
  ParamChecker checker;
  copy.Visit(checker);
  std::vector<ParamFault> faults = checker.Check();
  if constexpr (requires(const P& p, ParamCheck& c) { p.Check(c); }) {
    ParamCheck check;
    params.Check(check);
    faults.insert(faults.end(), check.faults.begin(), check.faults.end());
  }
  return faults;
}

/// Throws ConfigError when a rule of `params` is broken: its field is the first broken
/// rule's, its message lists them all ("; " between).
void ThrowParamFaults(const std::vector<ParamFault>& faults);

template <class P>
void ValidateParams(const P& params) {
  ThrowParamFaults(ParamFaults(params));
}

/// A struct with no parameters, for stages that need none.
struct NoParams {
  template <class V>
  void Visit(V&) {}
};

}  // namespace vtp
