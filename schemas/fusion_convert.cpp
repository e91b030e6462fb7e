#include "schemas/fusion_convert.h"

#include <algorithm>
#include <cstdint>

#include "schemas/convert_checks.h"

namespace vtp {

using convert::CheckCount;
using convert::CheckFinite;
using convert::CheckName;
using convert::Reject;

namespace {

static_assert(static_cast<int>(FusionPhase::kNone) == v1::FUSION_PHASE_NONE);
static_assert(static_cast<int>(FusionPhase::kApproach) == v1::FUSION_PHASE_APPROACH);
static_assert(static_cast<int>(FusionPhase::kMakeContact) == v1::FUSION_PHASE_MAKE_CONTACT);
static_assert(static_cast<int>(FusionPhase::kReorient) == v1::FUSION_PHASE_REORIENT);
static_assert(static_cast<int>(FusionPhase::kTwoFingerContact) ==
              v1::FUSION_PHASE_TWO_FINGER_CONTACT);
static_assert(static_cast<int>(FusionPhase::kGraspForce) == v1::FUSION_PHASE_GRASP_FORCE);
static_assert(static_cast<int>(FusionPhase::kMaintain) == v1::FUSION_PHASE_MAINTAIN);
static_assert(static_cast<int>(FusionPhase::kManipulate) == v1::FUSION_PHASE_MANIPULATE);
static_assert(static_cast<int>(FusionPhase::kExplore) == v1::FUSION_PHASE_EXPLORE);
static_assert(static_cast<int>(FusionPhase::kRelease) == v1::FUSION_PHASE_RELEASE);
static_assert(static_cast<int>(FusionPhase::kDone) == v1::FUSION_PHASE_DONE);
static_assert(static_cast<int>(PointCloud::Primitive::kNone) == v1::PointCloud::PRIMITIVE_NONE);
static_assert(static_cast<int>(PointCloud::Primitive::kPlane) == v1::PointCloud::PRIMITIVE_PLANE);
static_assert(static_cast<int>(PointCloud::Primitive::kCylinder) ==
              v1::PointCloud::PRIMITIVE_CYLINDER);

constexpr std::size_t kNameCapacity = FixedString<32>::kCapacity;

void ToProto(const Eigen::Vector3d& in, v1::Vector3* out) {
  out->set_x(in.x());
  out->set_y(in.y());
  out->set_z(in.z());
}

Eigen::Vector3d FromProto(const v1::Vector3& in) { return {in.x(), in.y(), in.z()}; }

bool CheckDiagonal(const google::protobuf::RepeatedField<double>& d, const char* where,
                   std::string* why) {
  if (d.size() != 6) {
    return Reject(why, where, std::to_string(d.size()) + " entries, must have 6");
  }
  if (!convert::AllFinite(d)) return Reject(why, where, "non-finite entry");
  return true;
}

}  // namespace

void ToProto(const Twist& in, v1::Twist* out) {
  out->set_body(in.body.c_str(), in.body.size());
  out->set_base(in.base.c_str(), in.base.size());
  out->set_expressed_in(in.expressed_in.c_str(), in.expressed_in.size());
  ToProto(in.linear_m_s, out->mutable_linear_m_s());
  ToProto(in.angular_rad_s, out->mutable_angular_rad_s());
}

bool FromProto(const v1::Twist& in, Twist* out, std::string* why) {
  if (!CheckName(in.body(), kNameCapacity, "Twist.body", why) ||
      !CheckName(in.base(), kNameCapacity, "Twist.base", why) ||
      !CheckName(in.expressed_in(), kNameCapacity, "Twist.expressed_in", why)) {
    return false;
  }
  const Eigen::Vector3d linear = FromProto(in.linear_m_s());
  const Eigen::Vector3d angular = FromProto(in.angular_rad_s());
  if (!linear.allFinite()) return Reject(why, "Twist.linear_m_s", "not finite");
  if (!angular.allFinite()) return Reject(why, "Twist.angular_rad_s", "not finite");
  out->body.assign(in.body());
  out->base.assign(in.base());
  out->expressed_in.assign(in.expressed_in());
  out->linear_m_s = linear;
  out->angular_rad_s = angular;
  return true;
}

void ToProto(const FusionState& in, v1::FusionState* out) {
  out->set_phase(static_cast<v1::FusionPhase>(in.phase));
  out->set_phase_entered_ns(in.phase_entered_ns);
  out->mutable_p_tact_diagonal()->Assign(in.p_tact_diagonal.begin(), in.p_tact_diagonal.end());
  out->mutable_p_vis_diagonal()->Assign(in.p_vis_diagonal.begin(), in.p_vis_diagonal.end());
  out->set_tactile_priority(in.tactile_priority);
  out->set_visual_error_norm(in.visual_error_norm);
  out->set_tactile_error_norm(in.tactile_error_norm);
}

bool FromProto(const v1::FusionState& in, FusionState* out, std::string* why) {
  if (!v1::FusionPhase_IsValid(in.phase())) {
    return Reject(why, "FusionState.phase", "unknown value " + std::to_string(in.phase()));
  }
  if (!CheckDiagonal(in.p_tact_diagonal(), "FusionState.p_tact_diagonal", why) ||
      !CheckDiagonal(in.p_vis_diagonal(), "FusionState.p_vis_diagonal", why) ||
      !CheckFinite(in.visual_error_norm(), "FusionState.visual_error_norm", why) ||
      !CheckFinite(in.tactile_error_norm(), "FusionState.tactile_error_norm", why)) {
    return false;
  }
  out->phase = static_cast<FusionPhase>(in.phase());
  out->phase_entered_ns = in.phase_entered_ns();
  std::copy(in.p_tact_diagonal().begin(), in.p_tact_diagonal().end(), out->p_tact_diagonal.begin());
  std::copy(in.p_vis_diagonal().begin(), in.p_vis_diagonal().end(), out->p_vis_diagonal.begin());
  out->tactile_priority = in.tactile_priority();
  out->visual_error_norm = in.visual_error_norm();
  out->tactile_error_norm = in.tactile_error_norm();
  return true;
}

void ToProto(const PointCloud& in, v1::PointCloud* out) {
  out->set_frame(in.frame.c_str(), in.frame.size());
  const int n = std::clamp(in.count, 0, PointCloud::kMaxPoints);
  auto* points = out->mutable_points_m();
  points->Resize(3 * n, 0.0f);
  float* p = points->mutable_data();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f& v = in.points_m[static_cast<std::size_t>(i)];
    p[3 * i] = v.x();
    p[3 * i + 1] = v.y();
    p[3 * i + 2] = v.z();
  }
  out->set_primitive(static_cast<v1::PointCloud::Primitive>(in.primitive));
  out->mutable_primitive_parameters()->Assign(in.primitive_parameters.begin(),
                                              in.primitive_parameters.end());
  out->set_surface_rms_error_m(in.surface_rms_error_m);
}

bool FromProto(const v1::PointCloud& in, PointCloud* out, std::string* why) {
  if (!CheckName(in.frame(), kNameCapacity, "PointCloud.frame", why)) return false;
  if (in.points_m_size() % 3 != 0) {
    return Reject(why, "PointCloud.points_m",
                  std::to_string(in.points_m_size()) + " values, not a multiple of 3");
  }
  const int n = in.points_m_size() / 3;
  if (!CheckCount(n, PointCloud::kMaxPoints, "PointCloud.points_m", why)) return false;
  if (!convert::AllFinite(in.points_m())) {
    return Reject(why, "PointCloud.points_m", "non-finite coordinate");
  }
  if (!v1::PointCloud::Primitive_IsValid(in.primitive())) {
    return Reject(why, "PointCloud.primitive", "unknown value " + std::to_string(in.primitive()));
  }
  const int k = in.primitive_parameters_size();
  if (k != 0 && k != 7) {
    return Reject(why, "PointCloud.primitive_parameters",
                  std::to_string(k) + " entries, must have 7 (or none)");
  }
  if (!convert::AllFinite(in.primitive_parameters())) {
    return Reject(why, "PointCloud.primitive_parameters", "non-finite entry");
  }
  if (!CheckFinite(in.surface_rms_error_m(), "PointCloud.surface_rms_error_m", why)) return false;
  out->frame.assign(in.frame());
  out->count = n;
  const float* p = in.points_m().data();
  for (int i = 0; i < PointCloud::kMaxPoints; ++i) {
    out->points_m[static_cast<std::size_t>(i)] =
        i < n ? Eigen::Vector3f(p[3 * i], p[3 * i + 1], p[3 * i + 2]) : Eigen::Vector3f::Zero();
  }
  out->primitive = static_cast<PointCloud::Primitive>(in.primitive());
  out->primitive_parameters.fill(0.0);
  std::copy(in.primitive_parameters().begin(), in.primitive_parameters().end(),
            out->primitive_parameters.begin());
  out->surface_rms_error_m = in.surface_rms_error_m();
  return true;
}

}  // namespace vtp
