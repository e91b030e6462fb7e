#pragma once
/// @file
/// PointCloud: during exploration, registers every contact on a sensor into the object
/// frame, p_c^o = X_OW·X_WS·p_c^s (framework paper), keeps them at least min_spacing_m
/// apart in a cloud of at most max_points (≤ PointCloud::kMaxPoints), and every
/// publish_every contact messages publishes the cloud with a fitted primitive (plane or
/// cylinder, point_cloud_fit.h) and its RMS surface error. A cylinder is refined from the
/// previous fit (one LM run) and fitted afresh from three starts whenever the cloud has
/// grown by a quarter since the last fresh fit.
///
/// Contacts are the centroids of a ContactSet (one point per contact with force above
/// min_force_n), on a flat sensor: p_c^s = (x_m, y_m, 0) in the sensor frame of
/// sensor_pose.h. A message that arrives before a world object pose and a sensor pose
/// are known is skipped (skipped_messages()). When too few points are in the cloud for
/// the primitive (3 for a plane, 6 for a cylinder) or the fit fails, the cloud is
/// published with primitive kNone.
///
/// Ports: in `contacts` (ContactSet, queue), `sensor_pose` (SensorPose, latest), `object`
/// (MarkerPose, latest, must carry X_WO); out `cloud` (PointCloud, in frame `frame`).
///
///   cloud:
///     kind: PointCloud
///     params: {primitive: cylinder, min_spacing_m: 0.0005, publish_every: 250}

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/fusion/fusion_types.h"
#include "stages/fusion/sensor_pose.h"
#include "stages/tactile/tactile_frame.h"
#include "stages/vision/vision_types.h"
#include "stages/visual_servo/point_cloud_fit.h"
#include "stages/visual_servo/visual_params.h"

namespace vtp {

struct PointCloudParams {
  std::string primitive = "cylinder";
  double min_spacing_m = 0.0005;
  int publish_every = 250;
  int max_points = PointCloud::kMaxPoints;
  double min_force_n = 0;
  std::string frame = "object";

  template <class V>
  void Visit(V& v) {
    v("primitive", primitive, "plane | cylinder | none: the surface fitted to the cloud")
        .OneOf({"plane", "cylinder", "none"});
    v("min_spacing_m", min_spacing_m, "a contact closer than this to a kept point is not added")
        .NonNegative();
    v("publish_every", publish_every, "publish the cloud (and fit) every N contact messages")
        .AtLeast(1);
    v("max_points", max_points, "cloud capacity, 1 to 2048; later points are not added")
        .InRange(1, PointCloud::kMaxPoints);
    v("min_force_n", min_force_n, "register a contact only when its force exceeds this")
        .NonNegative();
    v("frame", frame, "PointCloud.frame: the object frame the points are in")
        .Satisfies(visual::kFrameNameRule, visual::IsFrameName);
  }
  PointCloud::Primitive ParsedPrimitive() const;
};

/// The stage of kind "PointCloud" (the class name differs from the payload's).
class PointCloudStage final : public StageOf<PointCloudStage> {
 public:
  using Params = PointCloudParams;
  static constexpr std::string_view kKind = "PointCloud";
  static constexpr std::string_view kDoc =
      "registers contacts into the object frame (p_c^o = X_OW X_WS p_c^s), publishes the "
      "cloud with a fitted plane or cylinder and its RMS surface error";

  explicit PointCloudStage(const Params& p);
  void Start() override;
  void Process() override;

  const ContactCloud& cloud_points() const { return points_; }
  std::uint64_t skipped_messages() const { return skipped_; }
  std::uint64_t too_close() const { return too_close_; }
  std::uint64_t full() const { return full_; }
  std::vector<NamedCount> ExtraCounters() const override {
    return {{"points", static_cast<std::uint64_t>(points_.size())},
            {"skipped_messages", skipped_},
            {"too_close", too_close_},
            {"full", full_}};
  }

  InputPort<ContactSet> contacts{*this, "contacts"};
  InputPort<SensorPose> sensor_pose{*this, "sensor_pose", InputMode::kLatest};
  InputPort<MarkerPose> object{*this, "object", InputMode::kLatest};
  OutputPort<PointCloud> cloud{*this, "cloud"};

  /// Fills `out` from `points` with the primitive fitted (or kNone). A cylinder is
  /// refined from `*warm` (RefineCylinder) when given and ok, else fitted afresh; `*warm`
  /// is then updated. Public for tests.
  static void Fill(std::span<const Eigen::Vector3d> points, PointCloud::Primitive primitive,
                   PointCloud& out, CylinderFit* warm = nullptr);

 private:
  void Register(const Message<ContactSet>& m);
  void Publish(std::int64_t origin_ns);

  Params p_;
  PointCloud::Primitive primitive_;
  ContactCloud points_;
  std::unique_ptr<PointCloud> out_;  // 24 KB: off the stack
  Message<ContactSet> scratch_;
  int since_publish_ = 0;
  CylinderFit warm_;            // the last cylinder, the start of the next fit
  int points_at_full_fit_ = 0;  // a fresh three-start fit when the cloud grew 25 % since
  std::uint64_t skipped_ = 0;
  std::uint64_t too_close_ = 0;
  std::uint64_t full_ = 0;
};

}  // namespace vtp
