#include "schemas/servo_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/schemas/round_trip.h"

namespace vtp {
namespace {

using testing::RoundTrip;

TEST(ServoConvert, ServoStatusRoundTripsBothCameras) {
  ServoStatus in;
  in.valid = true;
  in.converged = true;
  in.error_px = {Eigen::Vector2d(1.5, -2.25), Eigen::Vector2d(-3, 4.125)};
  in.error_norm_px = 5.5;
  in.speed_m_s = 0.012;
  in.robot_W_m = Eigen::Vector3d(0.1, 0.2, 0.9);
  in.depth_m = {0.85, 0.9};
  in.triangulated = true;
  in.sigma_min = 120;
  in.sigma_max = 900;
  in.damping = 3;
  in.speed_limited = true;
  const ServoStatus out = RoundTrip<ServoStatus, v1::ServoStatus>(in);
  EXPECT_TRUE(out.valid && out.converged && out.triangulated && out.speed_limited);
  EXPECT_EQ(out.error_px[0], in.error_px[0]);
  EXPECT_EQ(out.error_px[1], in.error_px[1]);
  EXPECT_EQ(out.error_norm_px, 5.5);
  EXPECT_EQ(out.speed_m_s, 0.012);
  EXPECT_EQ(out.robot_W_m, in.robot_W_m);
  EXPECT_EQ(out.depth_m, in.depth_m);
  EXPECT_EQ(out.sigma_min, 120);
  EXPECT_EQ(out.sigma_max, 900);
  EXPECT_EQ(out.damping, 3);
}

TEST(ServoConvert, ServoStatusRejectsWrongCameraCountsAndNonFinite) {
  v1::ServoStatus proto;
  ToProto(ServoStatus{}, &proto);
  ServoStatus out;
  out.speed_m_s = 7;
  std::string why;
  proto.add_error_px();
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "ServoStatus.error_px: 3 entries, must have 2 (one per camera)");
  proto.mutable_error_px()->RemoveLast();
  proto.clear_depth_m();
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "ServoStatus.depth_m: 0 entries, must have 2 (one per camera)");
  ToProto(ServoStatus{}, &proto);
  proto.mutable_error_px(1)->set_y(NAN);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "ServoStatus.error_px: not finite");
  ToProto(ServoStatus{}, &proto);
  proto.set_sigma_max(INFINITY);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("ServoStatus.sigma_max"), std::string::npos) << why;
  EXPECT_EQ(out.speed_m_s, 7);  // untouched
}

TEST(ServoConvert, ServoEventRoundTripsBothKindsAndRejectsUnknownOnes) {
  for (const ServoEvent::Kind kind : {ServoEvent::Kind::kConverged, ServoEvent::Kind::kResumed}) {
    const ServoEvent out = RoundTrip<ServoEvent, v1::ServoEvent>({kind, 2.5, 0.001});
    EXPECT_EQ(out.kind, kind);
    EXPECT_EQ(out.error_norm_px, 2.5);
    EXPECT_EQ(out.speed_m_s, 0.001);
  }
  v1::ServoEvent proto;
  proto.set_kind(static_cast<v1::ServoEvent::Kind>(2));
  ServoEvent out;
  std::string why;
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "ServoEvent.kind: unknown value 2");
  proto.set_kind(v1::ServoEvent::KIND_RESUMED);
  proto.set_speed_m_s(NAN);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("ServoEvent.speed_m_s"), std::string::npos) << why;
}

}  // namespace
}  // namespace vtp
