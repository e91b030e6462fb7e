#include "schemas/fusion_convert.h"

#include <gtest/gtest.h>

#include "tests/schemas/round_trip.h"

#include <cmath>
#include <memory>
#include <string>

namespace vtp {
namespace {

using testing::RoundTrip;

TEST(FusionConvert, TwistRoundTripsWithItsFrames) {
  Twist in;
  in.body.assign("tool");
  in.base.assign("world");
  in.expressed_in.assign(std::string(31, 'e'));  // the longest name that fits
  in.linear_m_s = Eigen::Vector3d(0.01, -0.02, 0.03);
  in.angular_rad_s = Eigen::Vector3d(-0.1, 0.2, -1e-300);
  const Twist out = RoundTrip<Twist, v1::Twist>(in);
  EXPECT_EQ(out.body.view(), "tool");
  EXPECT_EQ(out.base.view(), "world");
  EXPECT_EQ(out.expressed_in, in.expressed_in);
  EXPECT_EQ(out.linear_m_s, in.linear_m_s);
  EXPECT_EQ(out.angular_rad_s, in.angular_rad_s);
}

TEST(FusionConvert, TwistRejectsLongNamesAndNonFinite) {
  v1::Twist proto;
  proto.set_body(std::string(32, 'b'));
  Twist out;
  std::string why;
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("Twist.body"), std::string::npos) << why;
  EXPECT_NE(why.find("32 bytes, at most 31"), std::string::npos) << why;
  proto.set_body("b");
  proto.mutable_angular_rad_s()->set_y(std::nan(""));
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("Twist.angular_rad_s"), std::string::npos) << why;
  proto.mutable_angular_rad_s()->set_y(0);
  EXPECT_TRUE(FromProto(proto, &out, &why)) << why;  // unset vectors are zero
  EXPECT_EQ(out.linear_m_s, Eigen::Vector3d::Zero());
}

TEST(FusionConvert, FusionStateRoundTripsEveryPhase) {
  for (int phase = 0; phase <= static_cast<int>(FusionPhase::kDone); ++phase) {
    FusionState in;
    in.phase = static_cast<FusionPhase>(phase);
    in.phase_entered_ns = 123456789012345 + phase;
    in.p_tact_diagonal = {1, 1, 0, 0, 0, 1};
    in.p_vis_diagonal = {0, 0, 1, 1, 1, 0};
    in.tactile_priority = phase % 2 == 0;
    in.visual_error_norm = 12.5;
    in.tactile_error_norm = 0.25;
    const FusionState out = RoundTrip<FusionState, v1::FusionState>(in);
    EXPECT_EQ(out.phase, in.phase);
    EXPECT_EQ(out.phase_entered_ns, in.phase_entered_ns);
    EXPECT_EQ(out.p_tact_diagonal, in.p_tact_diagonal);
    EXPECT_EQ(out.p_vis_diagonal, in.p_vis_diagonal);
    EXPECT_EQ(out.tactile_priority, in.tactile_priority);
    EXPECT_EQ(out.visual_error_norm, in.visual_error_norm);
    EXPECT_EQ(out.tactile_error_norm, in.tactile_error_norm);
  }
}

TEST(FusionConvert, FusionStateRejectsMalformed) {
  v1::FusionState proto;
  ToProto(FusionState{}, &proto);
  FusionState out;
  std::string why;
  proto.mutable_p_vis_diagonal()->Add(1.0);  // 7 entries
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("p_vis_diagonal: 7 entries, must have 6"), std::string::npos) << why;
  proto.mutable_p_vis_diagonal()->RemoveLast();
  proto.set_phase(static_cast<v1::FusionPhase>(11));
  EXPECT_FALSE(FromProto(proto, &out, &why));
  proto.set_phase(v1::FUSION_PHASE_EXPLORE);
  proto.set_tactile_error_norm(INFINITY);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  proto.set_tactile_error_norm(0);
  proto.clear_p_tact_diagonal();  // an empty message is not a state
  EXPECT_FALSE(FromProto(proto, &out, &why));
}

PointCloud SomeCloud(int n) {
  PointCloud c;
  c.frame.assign("object");
  c.count = n;
  for (int i = 0; i < n; ++i) {
    c.points_m[static_cast<std::size_t>(i)] = Eigen::Vector3f(0.001f * i, -0.5f, 0.25f + i);
  }
  c.primitive = PointCloud::Primitive::kCylinder;
  c.primitive_parameters = {0, 0, 0.1, 0, 0, 1, 0.02};
  c.surface_rms_error_m = 1.5e-4;
  return c;
}

TEST(FusionConvert, PointCloudRoundTripsUpToCapacity) {
  for (const int n : {0, 1, PointCloud::kMaxPoints}) {
    const PointCloud in = SomeCloud(n);
    const PointCloud out = RoundTrip<PointCloud, v1::PointCloud>(in);
    EXPECT_EQ(out.frame.view(), "object");
    ASSERT_EQ(out.count, n);
    for (int i = 0; i < n; ++i) ASSERT_EQ(out.points_m[i], in.points_m[i]) << i;
    if (n < PointCloud::kMaxPoints) {
      EXPECT_EQ(out.points_m[n], Eigen::Vector3f::Zero());
    }
    EXPECT_EQ(out.primitive, PointCloud::Primitive::kCylinder);
    EXPECT_EQ(out.primitive_parameters, in.primitive_parameters);
    EXPECT_EQ(out.surface_rms_error_m, in.surface_rms_error_m);
  }
}

TEST(FusionConvert, PointCloudRejectsMalformed) {
  v1::PointCloud proto;
  ToProto(SomeCloud(PointCloud::kMaxPoints), &proto);
  auto cloud = std::make_unique<PointCloud>();  // 24 KiB: keep it off the stack
  PointCloud* out = cloud.get();
  std::string why;
  proto.mutable_points_m()->Add(1.f);
  EXPECT_FALSE(FromProto(proto, out, &why));
  EXPECT_NE(why.find("not a multiple of 3"), std::string::npos) << why;
  proto.mutable_points_m()->Add(1.f);
  proto.mutable_points_m()->Add(1.f);
  EXPECT_FALSE(FromProto(proto, out, &why));
  EXPECT_NE(why.find("2049 entries, at most 2048"), std::string::npos) << why;

  ToProto(SomeCloud(3), &proto);
  proto.mutable_points_m()->Set(4, std::nanf(""));
  EXPECT_FALSE(FromProto(proto, out, &why));
  ToProto(SomeCloud(3), &proto);
  proto.mutable_primitive_parameters()->RemoveLast();
  EXPECT_FALSE(FromProto(proto, out, &why));
  proto.clear_primitive_parameters();  // none: all 0
  EXPECT_TRUE(FromProto(proto, out, &why)) << why;
  EXPECT_EQ(out->primitive_parameters[6], 0.0);
  proto.set_primitive(static_cast<v1::PointCloud::Primitive>(3));
  EXPECT_FALSE(FromProto(proto, out, &why));
}

}  // namespace
}  // namespace vtp
