#include "pipeline/params.h"

#include <array>
#include <utility>

#include "pipeline/config_error.h"

namespace vtp {

std::string_view UnitFromName(std::string_view name) {
  // Longest suffixes first, so "_ns" is not read as "_s".
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 19> kSuffixes{{
      {"_m_s_per_n", "m/s/N"},
      {"_per_n", "1/N"},
      {"_per_s", "1/s"},
      {"_rad_s", "rad/s"},
      {"_m_s", "m/s"},
      {"_n_m", "N/m"},
      {"_ns", "ns"},
      {"_us", "us"},
      {"_ms", "ms"},
      {"_hz", "Hz"},
      {"_mm", "mm"},
      {"_px", "px"},
      {"_rad", "rad"},
      {"_deg", "deg"},
      {"_pa", "Pa"},
      {"_m", "m"},
      {"_n", "N"},
      {"_s", "s"},
      {"_m2", "m^2"},
  }};
  for (const auto& [suffix, unit] : kSuffixes) {
    if (name.size() > suffix.size() && name.ends_with(suffix)) return unit;
  }
  return "";
}

bool ParamCheck::Parses(const std::function<void()>& parse) {
  try {
    parse();
    return true;
  } catch (const ConfigError& e) {
    faults.push_back({e.field(), e.what()});
    return false;
  }
}

std::vector<ParamFault> ParamChecker::Check() const {
  std::vector<ParamFault> faults;
  for (const ParamRule& rule : rules_) {
    if (std::optional<std::string> broken = rule.check()) {
      faults.push_back({rule.field, std::move(*broken)});
    }
  }
  return faults;
}

void ThrowParamFaults(const std::vector<ParamFault>& faults) {
  if (faults.empty()) return;
  std::string message;
  for (const ParamFault& f : faults) message += (message.empty() ? "" : "; ") + f.message;
  throw ConfigError(faults.front().field, message);
}

}  // namespace vtp
