#include "stages/plant/tool_script.h"

#include <cmath>
#include <string>

#include "pipeline/config_error.h"

namespace vtp {

void ToolScriptParams::Validate() const {
  Require(segments.size() % 7 == 0, "segments", segments.size(),
          "must hold whole 7-tuples [t_start_s, vx, vy, vz, wx, wy, wz]");
  for (std::size_t i = 0; i < segments.size(); ++i) {
    Require(std::isfinite(segments[i]), "segments[" + std::to_string(i) + "]", segments[i],
            "must be finite");
  }
  for (std::size_t i = 7; i < segments.size(); i += 7) {
    Require(segments[i] > segments[i - 7], "segments[" + std::to_string(i) + "]", segments[i],
            "start times must increase");
  }
}

ToolScript::ToolScript(const Params& p) : p_(p) { p_.Validate(); }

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
