#include "schemas/camera_truth_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "tests/schemas/round_trip.h"

namespace vtp {
namespace {

using testing::RoundTrip;

CameraTruth SomeTruth() {
  CameraTruth t;
  t.camera_id = 1;
  t.index = 42;
  t.time_s = 1.4;
  t.X_WC.translation_m = Eigen::Vector3d(0.06, 0, 0);
  t.X_CO.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  t.X_CO.translation_m = Eigen::Vector3d(0.01, 0.02, 0.8);
  t.marker_count = 2;
  for (int i = 0; i < 2; ++i) {
    CameraTruth::Marker& m = t.markers[static_cast<std::size_t>(i)];
    m.id = 10 + i;
    m.size_m = 0.03;
    m.X_CM.translation_m = Eigen::Vector3d(i, 0, 0.75);
    for (int k = 0; k < 4; ++k) m.corners_px[k] = Eigen::Vector2d(100 + k, 200 - i);
    m.visible = i == 0;
  }
  t.patch_count = 1;
  CameraTruth::Patch& p = t.patches[0];
  p.name.assign("corner");
  p.size_m = 0.02;
  p.center_px = Eigen::Vector2d(320.5, 240.25);
  for (int k = 0; k < 4; ++k) p.corners_px[k] = Eigen::Vector2d(300 + 10 * k, 230);
  p.H_from_first << 1.01, 0.02, 3, -0.01, 0.99, -4, 1e-5, 2e-5, 1;
  p.affine_from_first << 1.01, 0.02, 3, -0.01, 0.99, -4;
  p.visible = true;
  return t;
}

TEST(CameraTruthConvert, RoundTripsMarkersPatchesAndPoses) {
  const CameraTruth in = SomeTruth();
  const auto out = std::make_unique<CameraTruth>(RoundTrip<CameraTruth, v1::CameraTruth>(in));
  EXPECT_EQ(out->camera_id, 1u);
  EXPECT_EQ(out->index, 42);
  EXPECT_EQ(out->time_s, 1.4);
  EXPECT_EQ(out->X_WC.translation_m, in.X_WC.translation_m);
  EXPECT_EQ(out->X_CO.rotation.coeffs(), in.X_CO.rotation.coeffs());
  ASSERT_EQ(out->marker_count, 2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(out->markers[i].id, 10 + i);
    EXPECT_EQ(out->markers[i].size_m, 0.03);
    EXPECT_EQ(out->markers[i].X_CM.translation_m, in.markers[i].X_CM.translation_m);
    EXPECT_EQ(out->markers[i].corners_px, in.markers[i].corners_px);
    EXPECT_EQ(out->markers[i].visible, i == 0);
  }
  ASSERT_EQ(out->patch_count, 1);
  EXPECT_EQ(out->patches[0].name.view(), "corner");
  EXPECT_EQ(out->patches[0].center_px, in.patches[0].center_px);
  EXPECT_EQ(out->patches[0].corners_px, in.patches[0].corners_px);
  EXPECT_EQ(out->patches[0].H_from_first, in.patches[0].H_from_first);
  EXPECT_EQ(out->patches[0].affine_from_first, in.patches[0].affine_from_first);
  EXPECT_TRUE(out->patches[0].visible);
  EXPECT_EQ(out->patches[1].name.view(), "");  // past the count: defaults
  EXPECT_EQ(out->patches[1].H_from_first, Eigen::Matrix3d::Identity());
  EXPECT_EQ(out->patches[1].corners_px[2], Eigen::Vector2d::Zero());
}

TEST(CameraTruthConvert, NaNMappingsOfADegeneratePatchRoundTrip) {
  // CameraSim writes NaN frame-0 mappings for a patch attached to the camera (seen
  // edge-on in frame 0): a recording of them must replay; an infinity is still refused.
  CameraTruth in = SomeTruth();
  in.patches[0].affine_from_first.setConstant(std::nan(""));
  in.patches[0].H_from_first.setConstant(std::nan(""));
  v1::CameraTruth proto;
  ToProto(in, &proto);
  auto out = std::make_unique<CameraTruth>();
  std::string why;
  ASSERT_TRUE(FromProto(proto, out.get(), &why)) << why;
  EXPECT_TRUE(out->patches[0].affine_from_first.array().isNaN().all());
  EXPECT_TRUE(out->patches[0].H_from_first.array().isNaN().all());
  proto.mutable_patches(0)->set_affine_from_first(2, INFINITY);
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "CameraTruth.patches[0].affine_from_first: infinite entry");
}

TEST(CameraTruthConvert, RejectsMalformedEntriesNamingTheEntry) {
  v1::CameraTruth proto;
  ToProto(SomeTruth(), &proto);
  auto out = std::make_unique<CameraTruth>();
  out->index = -5;
  std::string why;
  proto.mutable_patches(0)->mutable_h_from_first()->RemoveLast();
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "CameraTruth.patches[0].h_from_first: 8 entries, must have 9");

  ToProto(SomeTruth(), &proto);
  proto.mutable_markers(1)->mutable_corners_px()->RemoveLast();
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "CameraTruth.markers[1].corners_px: 3 corners, must have 4");

  ToProto(SomeTruth(), &proto);
  proto.mutable_markers(0)->mutable_x_cm()->mutable_rotation()->set_x(NAN);
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "CameraTruth.markers[0].x_cm: rotation is not finite");

  ToProto(SomeTruth(), &proto);
  proto.add_markers();
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "CameraTruth.markers: 3 entries, at most 2");

  ToProto(SomeTruth(), &proto);
  proto.mutable_patches(0)->set_name(std::string(40, 'n'));
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_NE(why.find("CameraTruth.patches[0].name"), std::string::npos) << why;
  EXPECT_EQ(out->index, -5);  // untouched by every rejection
}

}  // namespace
}  // namespace vtp
