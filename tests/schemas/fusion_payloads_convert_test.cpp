#include "schemas/fusion_payloads_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/schemas/round_trip.h"

namespace vtp {
namespace {

using testing::RoundTrip;

Pose3 SomePose() {
  Pose3 p;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  p.translation_m = Eigen::Vector3d(0.1, -0.2, 0.35);
  return p;
}

TEST(FusionPayloadsConvert, SensorPoseRoundTripsWithItsFramesAndValidity) {
  for (const bool valid : {true, false}) {
    SensorPose in;
    in.sensor_id = 7;
    in.frame.assign("left_sensor");
    in.base.assign(std::string(31, 'w'));  // the longest name that fits
    in.valid = valid;
    in.X_WS = SomePose();
    const SensorPose out = RoundTrip<SensorPose, v1::SensorPose>(in);
    EXPECT_EQ(out.sensor_id, 7u);
    EXPECT_EQ(out.frame.view(), "left_sensor");
    EXPECT_EQ(out.base, in.base);
    EXPECT_EQ(out.valid, valid);
    EXPECT_EQ(out.X_WS.rotation.coeffs(), in.X_WS.rotation.coeffs());
    EXPECT_EQ(out.X_WS.translation_m, in.X_WS.translation_m);
  }
}

TEST(FusionPayloadsConvert, SensorPoseRejectsBadRotationAndLongNames) {
  v1::SensorPose proto;
  ToProto(SensorPose{}, &proto);
  proto.mutable_x_ws()->mutable_rotation()->set_w(2);
  SensorPose out;
  out.sensor_id = 99;
  std::string why;
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("SensorPose.x_ws: rotation quaternion has norm 2"), std::string::npos) << why;
  EXPECT_EQ(out.sensor_id, 99u);           // untouched
  proto.mutable_x_ws()->clear_rotation();  // unset: identity
  proto.set_frame(std::string(32, 'f'));
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("SensorPose.frame"), std::string::npos) << why;
  proto.set_frame("f");
  EXPECT_TRUE(FromProto(proto, &out, &why)) << why;
  EXPECT_TRUE(out.X_WS.rotation.isApprox(Eigen::Quaterniond::Identity()));
}

TEST(FusionPayloadsConvert, FramePoseRoundTripsAndRejectsNonFinite) {
  FramePose in;
  in.base.assign("world");
  in.body.assign("tool");
  in.rotation = SomePose().rotation;
  in.translation_m = Eigen::Vector3d(1, 2, 3);
  const FramePose out = RoundTrip<FramePose, v1::FramePose>(in);
  EXPECT_EQ(out.base.view(), "world");
  EXPECT_EQ(out.body.view(), "tool");
  EXPECT_EQ(out.rotation.coeffs(), in.rotation.coeffs());
  EXPECT_EQ(out.translation_m, in.translation_m);

  v1::FramePose proto;
  ToProto(in, &proto);
  proto.mutable_x_ab()->mutable_translation_m()->set_y(NAN);
  FramePose bad;
  std::string why;
  EXPECT_FALSE(FromProto(proto, &bad, &why));
  EXPECT_EQ(why, "FramePose.x_ab: translation_m is not finite");
  EXPECT_EQ(bad.translation_m, Eigen::Vector3d::Zero());
}

TEST(FusionPayloadsConvert, TactileServoStatusRoundTripsEveryChannel) {
  TactileServoStatus in;
  in.in_contact = true;
  in.pid_reset = true;
  in.saturated = true;
  in.contact_id = 3;
  in.error = Eigen::Vector4d(0.001, -0.002, 0.25, -0.3);
  in.command = Eigen::Vector4d(-0.01, 0.02, 0.005, 0.1);
  in.error_norm = in.error.norm();
  const TactileServoStatus out = RoundTrip<TactileServoStatus, v1::TactileServoStatus>(in);
  EXPECT_TRUE(out.in_contact && out.pid_reset && out.saturated);
  EXPECT_EQ(out.contact_id, 3);
  EXPECT_EQ(out.error, in.error);
  EXPECT_EQ(out.command, in.command);
  EXPECT_EQ(out.error_norm, in.error_norm);
  v1::TactileServoStatus proto;
  ToProto(in, &proto);
  EXPECT_EQ(proto.error_force_n(), 0.25);  // the channels keep their units' names
  EXPECT_EQ(proto.command_angle_rad_s(), 0.1);
}

TEST(FusionPayloadsConvert, TactileServoStatusRejectsNonFiniteAndBadContactIds) {
  v1::TactileServoStatus proto;
  ToProto(TactileServoStatus{}, &proto);
  TactileServoStatus out;
  std::string why;
  proto.set_error_angle_rad(INFINITY);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "TactileServoStatus.error: not finite");
  proto.set_error_angle_rad(0);
  proto.set_command_y_m_s(NAN);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "TactileServoStatus.command: not finite");
  proto.set_command_y_m_s(0);
  proto.set_contact_id(-2);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("TactileServoStatus.contact_id: -2"), std::string::npos) << why;
  proto.set_contact_id(-1);
  EXPECT_TRUE(FromProto(proto, &out, &why)) << why;
}

}  // namespace
}  // namespace vtp
