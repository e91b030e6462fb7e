#include "stages/visual_servo/point_cloud.h"

#include <algorithm>
#include <cmath>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/visual_servo/visual_params.h"

namespace vtp {

PointCloud::Primitive PointCloudParams::ParsedPrimitive() const {
  if (primitive == "plane") return PointCloud::Primitive::kPlane;
  if (primitive == "cylinder") return PointCloud::Primitive::kCylinder;
  if (primitive == "none") return PointCloud::Primitive::kNone;
  throw ConfigError("primitive", "primitive = " + primitive + ": must be plane, cylinder or none");
}

PointCloudStage::PointCloudStage(const Params& p)
    : p_((ValidateParams(p), p)),
      primitive_(p.ParsedPrimitive()),
      points_(p.min_spacing_m, p.max_points),
      out_(std::make_unique<PointCloud>()) {
  out_->frame.assign(p_.frame);
}

void PointCloudStage::Start() {
  points_.Clear();
  since_publish_ = 0;
  warm_ = CylinderFit{};
  points_at_full_fit_ = 0;
}

void PointCloudStage::Fill(std::span<const Eigen::Vector3d> points, PointCloud::Primitive primitive,
                           PointCloud& out, CylinderFit* warm) {
  const int n = std::min<int>(static_cast<int>(points.size()), PointCloud::kMaxPoints);
  out.count = n;
  for (int i = 0; i < n; ++i) {
    out.points_m[static_cast<std::size_t>(i)] = points[static_cast<std::size_t>(i)].cast<float>();
  }
  out.primitive = PointCloud::Primitive::kNone;
  out.primitive_parameters.fill(0);
  out.surface_rms_error_m = 0;
  if (primitive == PointCloud::Primitive::kPlane) {
    const PlaneFit f = FitPlane(points);
    if (f.ok) {
      out.primitive = primitive;
      out.primitive_parameters = {f.normal.x(), f.normal.y(), f.normal.z(), f.offset_m, 0, 0, 0};
      out.surface_rms_error_m = f.rms_m;
    }
  } else if (primitive == PointCloud::Primitive::kCylinder) {
    const CylinderFit f =
        warm != nullptr && warm->ok ? RefineCylinder(points, *warm) : FitCylinder(points);
    if (warm != nullptr) *warm = f;
    if (f.ok) {
      out.primitive = primitive;
      out.primitive_parameters = {
          f.axis_point_m.x(),   f.axis_point_m.y(),   f.axis_point_m.z(), f.axis_direction.x(),
          f.axis_direction.y(), f.axis_direction.z(), f.radius_m};
      out.surface_rms_error_m = f.rms_m;
    }
  }
}

void PointCloudStage::Register(const Message<ContactSet>& m) {
  const Message<MarkerPose>* o = object.Latest();
  const Message<SensorPose>* s = sensor_pose.Latest();
  if (o == nullptr || s == nullptr || !o->payload.valid || !o->payload.has_world ||
      !s->payload.valid) {
    ++skipped_;
    return;
  }
  const Eigen::Isometry3d X_WO = o->payload.X_WO.ToIsometry();
  const Eigen::Isometry3d X_WS = s->payload.X_WS.ToIsometry();
  if (!X_WO.matrix().allFinite() || !X_WS.matrix().allFinite()) {
    CountBadInput();
    ++skipped_;
    return;
  }
  const int n = std::clamp(m.payload.count, 0, ContactSet::kMaxContacts);
  for (int k = 0; k < n; ++k) {
    const ContactSet::Contact& c = m.payload.contacts[static_cast<std::size_t>(k)];
    if (!(c.force_n > p_.min_force_n)) continue;
    switch (points_.Add(RegisterContact(X_WO, X_WS, Eigen::Vector3d(c.x_m, c.y_m, 0)))) {
      case ContactCloud::AddResult::kAdded:
        break;
      case ContactCloud::AddResult::kTooClose:
        ++too_close_;
        break;
      case ContactCloud::AddResult::kFull:
        ++full_;
        break;
      case ContactCloud::AddResult::kNotFinite:
        CountBadInput();
        break;
    }
  }
}

void PointCloudStage::Publish(std::int64_t origin_ns) {
  if (points_.size() * 4 >= points_at_full_fit_ * 5 + 4) {  // grew by a quarter (or first)
    warm_ = CylinderFit{};
    points_at_full_fit_ = points_.size();
  }
  Fill(points_.points(), primitive_, *out_, &warm_);
  cloud.Emit(*out_, origin_ns);
}

void PointCloudStage::Process() {
  while (contacts.Read(scratch_)) {
    Register(scratch_);
    if (++since_publish_ >= p_.publish_every) {
      since_publish_ = 0;
      Publish(scratch_.origin_ns);
    }
  }
}

}  // namespace vtp
