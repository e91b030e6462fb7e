#include "stages/plant/tool_script.h"

#include <cmath>
#include <string>

#include "pipeline/params.h"

namespace vtp {

bool ToolScriptParams::AllFinite(const std::vector<double>& segments) {
  for (double x : segments) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

bool ToolScriptParams::StartTimesIncrease(const std::vector<double>& segments) {
  for (std::size_t i = 7; i < segments.size(); i += 7) {
    if (!(segments[i] > segments[i - 7])) return false;
  }
  return true;
}

ToolScript::ToolScript(const Params& p) : p_(p) { ValidateParams(p_); }

Eigen::Matrix<double, 6, 1> ToolScript::TwistAt(double t_s) const {
  Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t i = 0; i < p_.segments.size() && p_.segments[i] <= t_s; i += 7) {
    for (int k = 0; k < 6; ++k) v[k] = p_.segments[i + 1 + static_cast<std::size_t>(k)];
  }
  return v;
}

void ToolScript::Process() {
  while (truth.Read(in_)) {
    const Eigen::Matrix<double, 6, 1> v = TwistAt(in_.payload.time_s);
    Twist out;
    out.body.assign("tool");
    out.base.assign("world");
    out.expressed_in.assign("world");
    out.linear_m_s = v.head<3>();
    out.angular_rad_s = v.tail<3>();
    twist.Emit(out, in_.origin_ns);
  }
}

}  // namespace vtp
