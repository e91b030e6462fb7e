#include "schemas/vision_convert.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "schemas/convert_checks.h"

namespace vtp {

using convert::CheckCount;
using convert::CheckFinite;
using convert::CheckName;
using convert::Reject;

namespace {

static_assert(static_cast<int>(WarpKind::kTranslation) == v1::WARP_KIND_TRANSLATION);
static_assert(static_cast<int>(WarpKind::kSimilarity) == v1::WARP_KIND_SIMILARITY);
static_assert(static_cast<int>(WarpKind::kAffine) == v1::WARP_KIND_AFFINE);
static_assert(static_cast<int>(WarpKind::kHomography) == v1::WARP_KIND_HOMOGRAPHY);

constexpr std::size_t kNameCapacity = FixedString<32>::kCapacity;

int Clamped(int count, int capacity) { return std::clamp(count, 0, capacity); }

bool CheckObservation(const v1::MarkerObservation& m, std::string* why) {
  const char* where = "MarkerPose.markers";
  if (m.corners_px_size() != 4) {
    return Reject(why, where,
                  "marker " + std::to_string(m.id()) + " has " +
                      std::to_string(m.corners_px_size()) + " corners, must have 4");
  }
  for (const v1::Vector2f& c : m.corners_px()) {
    if (!CheckFinite(c.x(), where, why) || !CheckFinite(c.y(), where, why)) return false;
  }
  Pose3 scratch;
  return FromProto(m.x_cm(), &scratch, why, "MarkerPose.markers.x_cm") &&
         CheckFinite(m.reprojection_error_px(), where, why);
}

void ToProto(const MarkerObservation& in, v1::MarkerObservation* out) {
  out->set_id(in.id);
  auto* corners = out->mutable_corners_px();
  corners->Clear();
  for (const Eigen::Vector2f& c : in.corners_px) {
    v1::Vector2f* p = corners->Add();
    p->set_x(c.x());
    p->set_y(c.y());
  }
  ToProto(in.X_CM, out->mutable_x_cm());
  out->set_reprojection_error_px(in.reprojection_error_px);
}

bool CheckPatch(const v1::TrackedPatches::Patch& p, std::string* why) {
  const char* where = "TrackedPatches.patches";
  if (!CheckName(p.name(), kNameCapacity, "TrackedPatches.patches.name", why)) return false;
  if (!v1::WarpKind_IsValid(p.warp())) {
    return Reject(why, where, "unknown warp " + std::to_string(p.warp()));
  }
  const int n = WarpParameterCount(static_cast<WarpKind>(p.warp()));
  if (p.parameters_size() != n) {
    return Reject(why, where,
                  "patch '" + p.name() + "' has " + std::to_string(p.parameters_size()) +
                      " warp parameters, its warp has " + std::to_string(n));
  }
  if (!convert::AllFinite(p.parameters())) return Reject(why, where, "non-finite warp parameter");
  if (!CheckFinite(p.center_px().x(), where, why) || !CheckFinite(p.center_px().y(), where, why) ||
      !CheckFinite(p.residual(), where, why)) {
    return false;
  }
  if (p.iterations() < 0) return Reject(why, where, "iterations < 0");
  return true;
}

}  // namespace

int WarpParameterCount(WarpKind warp) { return 2 * (static_cast<int>(warp) + 1); }

void ToProto(const Pose3& in, v1::Pose* out) {
  v1::Quaternion* q = out->mutable_rotation();
  q->set_x(in.rotation.x());
  q->set_y(in.rotation.y());
  q->set_z(in.rotation.z());
  q->set_w(in.rotation.w());
  v1::Vector3* t = out->mutable_translation_m();
  t->set_x(in.translation_m.x());
  t->set_y(in.translation_m.y());
  t->set_z(in.translation_m.z());
}

bool FromProto(const v1::Pose& in, Pose3* out, std::string* why, std::string_view where) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (in.has_rotation()) {
    const v1::Quaternion& r = in.rotation();
    q = Eigen::Quaterniond(r.w(), r.x(), r.y(), r.z());
    if (!q.coeffs().allFinite()) return Reject(why, where, "rotation is not finite");
    const double norm2 = q.squaredNorm();
    if (std::abs(std::sqrt(norm2) - 1.0) > 1e-3) {
      return Reject(
          why, where,
          "rotation quaternion has norm " + std::to_string(std::sqrt(norm2)) + ", must be 1");
    }
    if (std::abs(norm2 - 1.0) > 1e-12) q.normalize();
  }
  const v1::Vector3& t = in.translation_m();
  const Eigen::Vector3d translation(t.x(), t.y(), t.z());
  if (!translation.allFinite()) return Reject(why, where, "translation_m is not finite");
  out->rotation = q;
  out->translation_m = translation;
  return true;
}

void ToProto(const MarkerPose& in, v1::MarkerPose* out) {
  out->set_camera_id(in.camera_id);
  out->set_object(in.object.c_str(), in.object.size());
  out->set_valid(in.valid);
  ToProto(in.X_CO, out->mutable_x_co());
  out->set_has_world(in.has_world);
  ToProto(in.X_WO, out->mutable_x_wo());
  out->set_reprojection_error_px(in.reprojection_error_px);
  out->set_tracking(in.tracking);
  auto* markers = out->mutable_markers();
  markers->Clear();
  const int n = Clamped(in.marker_count, MarkerPose::kMaxMarkers);
  for (int i = 0; i < n; ++i) ToProto(in.markers[static_cast<std::size_t>(i)], markers->Add());
}

bool FromProto(const v1::MarkerPose& in, MarkerPose* out, std::string* why) {
  if (!CheckName(in.object(), kNameCapacity, "MarkerPose.object", why) ||
      !CheckCount(in.markers_size(), MarkerPose::kMaxMarkers, "MarkerPose.markers", why) ||
      !CheckFinite(in.reprojection_error_px(), "MarkerPose.reprojection_error_px", why)) {
    return false;
  }
  Pose3 x_co, x_wo;
  if (!FromProto(in.x_co(), &x_co, why, "MarkerPose.x_co") ||
      !FromProto(in.x_wo(), &x_wo, why, "MarkerPose.x_wo")) {
    return false;
  }
  for (const v1::MarkerObservation& m : in.markers()) {
    if (!CheckObservation(m, why)) return false;
  }
  out->camera_id = in.camera_id();
  out->object.assign(in.object());
  out->valid = in.valid();
  out->X_CO = x_co;
  out->has_world = in.has_world();
  out->X_WO = x_wo;
  out->reprojection_error_px = in.reprojection_error_px();
  out->tracking = in.tracking();
  out->marker_count = in.markers_size();
  for (int i = 0; i < MarkerPose::kMaxMarkers; ++i) {
    MarkerObservation& m = out->markers[static_cast<std::size_t>(i)];
    if (i >= in.markers_size()) {
      // Not `= MarkerObservation{}`: Eigen vectors default-construct uninitialized.
      m.id = 0;
      m.corners_px.fill(Eigen::Vector2f::Zero());
      m.X_CM = Pose3{};
      m.reprojection_error_px = 0;
      continue;
    }
    const v1::MarkerObservation& p = in.markers(i);
    m.id = p.id();
    for (std::size_t k = 0; k < 4; ++k) {
      const v1::Vector2f& c = p.corners_px(static_cast<int>(k));
      m.corners_px[k] = Eigen::Vector2f(c.x(), c.y());
    }
    FromProto(p.x_cm(), &m.X_CM);  // checked above
    m.reprojection_error_px = p.reprojection_error_px();
  }
  return true;
}

void ToProto(const TrackedPatches& in, v1::TrackedPatches* out) {
  out->set_camera_id(in.camera_id);
  auto* patches = out->mutable_patches();
  patches->Clear();
  const int n = Clamped(in.count, TrackedPatches::kMaxPatches);
  for (int i = 0; i < n; ++i) {
    const TrackedPatches::Patch& p = in.patches[static_cast<std::size_t>(i)];
    v1::TrackedPatches::Patch* q = patches->Add();
    q->set_name(p.name.c_str(), p.name.size());
    q->set_warp(static_cast<v1::WarpKind>(p.warp));
    const int k = std::min(WarpParameterCount(p.warp), static_cast<int>(p.parameters.size()));
    q->mutable_parameters()->Assign(p.parameters.begin(), p.parameters.begin() + k);
    q->mutable_center_px()->set_x(p.center_px.x());
    q->mutable_center_px()->set_y(p.center_px.y());
    q->set_residual(p.residual);
    q->set_converged(p.converged);
    q->set_reacquired(p.reacquired);
    q->set_iterations(p.iterations);
  }
}

bool FromProto(const v1::TrackedPatches& in, TrackedPatches* out, std::string* why) {
  if (!CheckCount(in.patches_size(), TrackedPatches::kMaxPatches, "TrackedPatches.patches", why)) {
    return false;
  }
  for (const auto& p : in.patches()) {
    if (!CheckPatch(p, why)) return false;
  }
  out->camera_id = in.camera_id();
  out->count = in.patches_size();
  for (int i = 0; i < TrackedPatches::kMaxPatches; ++i) {
    TrackedPatches::Patch& p = out->patches[static_cast<std::size_t>(i)];
    if (i >= in.patches_size()) {
      p = TrackedPatches::Patch{};
      continue;
    }
    const v1::TrackedPatches::Patch& q = in.patches(i);
    p.name.assign(q.name());
    p.warp = static_cast<WarpKind>(q.warp());
    p.parameters.fill(0.0);
    std::copy(q.parameters().begin(), q.parameters().end(), p.parameters.begin());
    p.center_px = Eigen::Vector2d(q.center_px().x(), q.center_px().y());
    p.residual = q.residual();
    p.converged = q.converged();
    p.reacquired = q.reacquired();
    p.iterations = q.iterations();
  }
  return true;
}

}  // namespace vtp
