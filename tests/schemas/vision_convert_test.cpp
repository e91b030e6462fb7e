#include "schemas/vision_convert.h"

#include <gtest/gtest.h>

#include "tests/schemas/round_trip.h"

#include <cmath>
#include <limits>
#include <string>

namespace vtp {
namespace {

using testing::RoundTrip;

Pose3 SomePose(double angle) {
  Pose3 p;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()));
  p.translation_m = Eigen::Vector3d(0.1, -0.2, 0.75 + angle);
  return p;
}

void ExpectSamePose(const Pose3& a, const Pose3& b) {
  EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs());
  EXPECT_EQ(a.translation_m, b.translation_m);
}

MarkerPose TwoMarkers() {
  MarkerPose m;
  m.camera_id = 1;
  m.object.assign("tube");
  m.valid = true;
  m.X_CO = SomePose(0.4);
  m.has_world = true;
  m.X_WO = SomePose(-1.2);
  m.reprojection_error_px = 0.35;
  m.tracking = true;
  m.marker_count = 2;
  for (int i = 0; i < 2; ++i) {
    MarkerObservation& o = m.markers[static_cast<std::size_t>(i)];
    o.id = 23 + i;
    for (int k = 0; k < 4; ++k) o.corners_px[k] = Eigen::Vector2f(10.5f * k + i, 20.25f - k);
    o.X_CM = SomePose(0.1 * i);
    o.reprojection_error_px = 0.2 + i;
  }
  return m;
}

TEST(VisionConvert, PoseRoundTripsBitForBit) {
  const Pose3 in = SomePose(2.0);
  v1::Pose proto;
  ToProto(in, &proto);
  Pose3 out;
  ASSERT_TRUE(FromProto(proto, &out));
  ExpectSamePose(in, out);
  EXPECT_EQ(proto.rotation().w(), in.rotation.w());
}

TEST(VisionConvert, UnsetRotationIsIdentityAndNearUnitIsNormalized) {
  v1::Pose proto;
  proto.mutable_translation_m()->set_z(1.5);
  Pose3 out;
  out.rotation = Eigen::Quaterniond(0, 1, 0, 0);
  ASSERT_TRUE(FromProto(proto, &out));
  EXPECT_EQ(out.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(out.translation_m.z(), 1.5);

  proto.mutable_rotation()->set_w(1.0005);  // a float-precision producer
  ASSERT_TRUE(FromProto(proto, &out));
  EXPECT_NEAR(out.rotation.norm(), 1.0, 1e-15);
}

TEST(VisionConvert, PoseRejectsZeroAndNonFiniteRotation) {
  v1::Pose proto;
  proto.mutable_rotation();  // set but all zero
  Pose3 out;
  std::string why;
  EXPECT_FALSE(FromProto(proto, &out, &why, "MarkerPose.x_co"));
  EXPECT_NE(why.find("MarkerPose.x_co: rotation quaternion has norm 0"), std::string::npos) << why;
  proto.mutable_rotation()->set_w(std::nan(""));
  EXPECT_FALSE(FromProto(proto, &out, &why));
  proto.mutable_rotation()->set_w(1);
  proto.mutable_translation_m()->set_x(std::numeric_limits<double>::infinity());
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("translation_m"), std::string::npos) << why;
}

TEST(VisionConvert, MarkerPoseRoundTrips) {
  const MarkerPose in = TwoMarkers();
  const MarkerPose out = RoundTrip<MarkerPose, v1::MarkerPose>(in);
  EXPECT_EQ(out.camera_id, 1u);
  EXPECT_EQ(out.object.view(), "tube");
  EXPECT_TRUE(out.valid);
  ExpectSamePose(out.X_CO, in.X_CO);
  EXPECT_TRUE(out.has_world);
  ExpectSamePose(out.X_WO, in.X_WO);
  EXPECT_EQ(out.reprojection_error_px, 0.35);
  EXPECT_TRUE(out.tracking);
  ASSERT_EQ(out.marker_count, 2);
  for (int i = 0; i < 2; ++i) {
    const MarkerObservation& a = in.markers[static_cast<std::size_t>(i)];
    const MarkerObservation& b = out.markers[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.id, b.id);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(a.corners_px[k], b.corners_px[k]);
    ExpectSamePose(a.X_CM, b.X_CM);
    EXPECT_EQ(a.reprojection_error_px, b.reprojection_error_px);
  }
  EXPECT_EQ(out.markers[2].id, 0);
  EXPECT_EQ(out.markers[2].corners_px[0], Eigen::Vector2f::Zero());
}

TEST(VisionConvert, InvalidMarkerPoseWithNoMarkersRoundTrips) {
  MarkerPose in;  // valid = false, identity poses, no markers
  const MarkerPose out = RoundTrip<MarkerPose, v1::MarkerPose>(in);
  EXPECT_FALSE(out.valid);
  EXPECT_EQ(out.marker_count, 0);
  EXPECT_TRUE(out.object.empty());
  ExpectSamePose(out.X_CO, Pose3{});
}

TEST(VisionConvert, MarkerPoseRejectsWhatTheArraysCannotHold) {
  v1::MarkerPose proto;
  ToProto(TwoMarkers(), &proto);
  MarkerPose out;
  std::string why;
  for (int i = 0; i < MarkerPose::kMaxMarkers - 2; ++i) *proto.add_markers() = proto.markers(0);
  EXPECT_TRUE(FromProto(proto, &out, &why)) << why;  // exactly 16
  EXPECT_EQ(out.marker_count, 16);
  *proto.add_markers() = proto.markers(0);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("MarkerPose.markers: 17 entries, at most 16"), std::string::npos) << why;

  ToProto(TwoMarkers(), &proto);
  proto.mutable_markers(1)->mutable_corners_px()->RemoveLast();
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("3 corners, must have 4"), std::string::npos) << why;

  ToProto(TwoMarkers(), &proto);
  proto.set_object(std::string(32, 'o'));  // FixedString<32> holds 31
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("MarkerPose.object"), std::string::npos) << why;

  ToProto(TwoMarkers(), &proto);
  proto.mutable_markers(0)->mutable_corners_px(2)->set_x(std::nanf(""));
  EXPECT_FALSE(FromProto(proto, &out, &why));

  ToProto(TwoMarkers(), &proto);
  proto.mutable_markers(0)->mutable_x_cm()->mutable_rotation()->set_w(3);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("markers.x_cm"), std::string::npos) << why;
}

TrackedPatches EveryWarp() {
  TrackedPatches t;
  t.camera_id = 4;
  t.count = 4;
  for (int i = 0; i < 4; ++i) {
    TrackedPatches::Patch& p = t.patches[static_cast<std::size_t>(i)];
    p.name.assign("patch" + std::to_string(i));
    p.warp = static_cast<WarpKind>(i);
    for (int k = 0; k < WarpParameterCount(p.warp); ++k) p.parameters[k] = 0.5 * k - i;
    p.center_px = Eigen::Vector2d(320.5 + i, 240.25);
    p.residual = 3.5;
    p.converged = i != 2;
    p.reacquired = i == 3;
    p.iterations = 7 + i;
  }
  return t;
}

TEST(VisionConvert, TrackedPatchesRoundTripEveryWarp) {
  const TrackedPatches in = EveryWarp();
  const TrackedPatches out = RoundTrip<TrackedPatches, v1::TrackedPatches>(in);
  EXPECT_EQ(out.camera_id, 4u);
  ASSERT_EQ(out.count, 4);
  for (int i = 0; i < 4; ++i) {
    const auto& a = in.patches[static_cast<std::size_t>(i)];
    const auto& b = out.patches[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.warp, b.warp);
    EXPECT_EQ(a.parameters, b.parameters);
    EXPECT_EQ(a.center_px, b.center_px);
    EXPECT_EQ(a.residual, b.residual);
    EXPECT_EQ(a.converged, b.converged);
    EXPECT_EQ(a.reacquired, b.reacquired);
    EXPECT_EQ(a.iterations, b.iterations);
  }
  v1::TrackedPatches proto;
  ToProto(in, &proto);
  EXPECT_EQ(proto.patches(0).parameters_size(), 2);  // only the warp's parameters travel
  EXPECT_EQ(proto.patches(3).parameters_size(), 8);
}

TEST(VisionConvert, TrackedPatchesRejectMalformed) {
  v1::TrackedPatches proto;
  ToProto(EveryWarp(), &proto);
  TrackedPatches out;
  std::string why;
  proto.mutable_patches(1)->add_parameters(1.0);  // similarity with 5
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("5 warp parameters, its warp has 4"), std::string::npos) << why;

  ToProto(EveryWarp(), &proto);
  proto.mutable_patches(0)->set_warp(static_cast<v1::WarpKind>(4));
  EXPECT_FALSE(FromProto(proto, &out, &why));

  ToProto(EveryWarp(), &proto);
  for (int i = 0; i < 5; ++i) *proto.add_patches() = proto.patches(0);
  EXPECT_FALSE(FromProto(proto, &out, &why));  // 9 > kMaxPatches

  ToProto(EveryWarp(), &proto);
  proto.mutable_patches(2)->set_residual(std::nan(""));
  EXPECT_FALSE(FromProto(proto, &out, &why));

  ToProto(EveryWarp(), &proto);
  proto.mutable_patches(2)->set_iterations(-1);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(out.count, 0);  // never touched
}

}  // namespace
}  // namespace vtp
