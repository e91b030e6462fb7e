#include "schemas/servo_convert.h"

#include <array>

#include "schemas/convert_checks.h"
#include "schemas/vector_convert.h"

namespace vtp {

using convert::CheckFinite;
using convert::Reject;
using convert::SetVector;
using convert::ToEigen;

static_assert(static_cast<int>(ServoEvent::Kind::kConverged) == v1::ServoEvent::KIND_CONVERGED);
static_assert(static_cast<int>(ServoEvent::Kind::kResumed) == v1::ServoEvent::KIND_RESUMED);

void ToProto(const ServoStatus& in, v1::ServoStatus* out) {
  out->set_valid(in.valid);
  out->set_converged(in.converged);
  auto* errors = out->mutable_error_px();
  errors->Clear();
  for (const Eigen::Vector2d& e : in.error_px) SetVector(e, errors->Add());
  out->set_error_norm_px(in.error_norm_px);
  out->set_speed_m_s(in.speed_m_s);
  SetVector(in.robot_W_m, out->mutable_robot_w_m());
  out->mutable_depth_m()->Assign(in.depth_m.begin(), in.depth_m.end());
  out->set_triangulated(in.triangulated);
  out->set_sigma_min(in.sigma_min);
  out->set_sigma_max(in.sigma_max);
  out->set_damping(in.damping);
  out->set_speed_limited(in.speed_limited);
}

bool FromProto(const v1::ServoStatus& in, ServoStatus* out, std::string* why) {
  if (in.error_px_size() != 2) {
    return Reject(why, "ServoStatus.error_px",
                  std::to_string(in.error_px_size()) + " entries, must have 2 (one per camera)");
  }
  if (in.depth_m_size() != 2) {
    return Reject(why, "ServoStatus.depth_m",
                  std::to_string(in.depth_m_size()) + " entries, must have 2 (one per camera)");
  }
  const std::array<Eigen::Vector2d, 2> error{ToEigen(in.error_px(0)), ToEigen(in.error_px(1))};
  const Eigen::Vector3d robot = ToEigen(in.robot_w_m());
  if (!error[0].allFinite() || !error[1].allFinite()) {
    return Reject(why, "ServoStatus.error_px", "not finite");
  }
  if (!robot.allFinite()) return Reject(why, "ServoStatus.robot_w_m", "not finite");
  if (!convert::AllFinite(in.depth_m())) return Reject(why, "ServoStatus.depth_m", "not finite");
  if (!CheckFinite(in.error_norm_px(), "ServoStatus.error_norm_px", why) ||
      !CheckFinite(in.speed_m_s(), "ServoStatus.speed_m_s", why) ||
      !CheckFinite(in.sigma_min(), "ServoStatus.sigma_min", why) ||
      !CheckFinite(in.sigma_max(), "ServoStatus.sigma_max", why) ||
      !CheckFinite(in.damping(), "ServoStatus.damping", why)) {
    return false;
  }
  out->valid = in.valid();
  out->converged = in.converged();
  out->error_px = error;
  out->error_norm_px = in.error_norm_px();
  out->speed_m_s = in.speed_m_s();
  out->robot_W_m = robot;
  out->depth_m = {in.depth_m(0), in.depth_m(1)};
  out->triangulated = in.triangulated();
  out->sigma_min = in.sigma_min();
  out->sigma_max = in.sigma_max();
  out->damping = in.damping();
  out->speed_limited = in.speed_limited();
  return true;
}

void ToProto(const ServoEvent& in, v1::ServoEvent* out) {
  out->set_kind(static_cast<v1::ServoEvent::Kind>(in.kind));
  out->set_error_norm_px(in.error_norm_px);
  out->set_speed_m_s(in.speed_m_s);
}

bool FromProto(const v1::ServoEvent& in, ServoEvent* out, std::string* why) {
  if (!v1::ServoEvent::Kind_IsValid(in.kind())) {
    return Reject(why, "ServoEvent.kind", "unknown value " + std::to_string(in.kind()));
  }
  if (!CheckFinite(in.error_norm_px(), "ServoEvent.error_norm_px", why) ||
      !CheckFinite(in.speed_m_s(), "ServoEvent.speed_m_s", why)) {
    return false;
  }
  out->kind = static_cast<ServoEvent::Kind>(in.kind());
  out->error_norm_px = in.error_norm_px();
  out->speed_m_s = in.speed_m_s();
  return true;
}

}  // namespace vtp
