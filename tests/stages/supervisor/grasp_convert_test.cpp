#include "schemas/grasp_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "wire/wire_type.h"

namespace vtp {
namespace {

GripperCommand Sample() {
  GripperCommand c;
  c.phase = FusionPhase::kMaintain;
  c.approach_speed_m_s = 0.001;
  c.v_tool_m_s = -0.002;
  c.v_gripper_m_s = 0.003;
  c.finger_closing_m_s = {0.004, -0.005};
  c.roll_rad_s = -0.25;
  c.repush_finger = 1;
  c.repush_m_s = Eigen::Vector3d(0.1, 0, 0.9) * 1e-3;
  c.stop = true;
  c.flags = 0b1100;  // TOUCH | SLIP
  c.finger_force_n = {1.1, 0.9};
  c.desired_force_n = 1.2;
  return c;
}

TEST(GraspConvert, GripperCommandRoundTrips) {
  const GripperCommand in = Sample();
  v1::GripperCommand proto;
  ToProto(in, &proto);
  v1::GripperCommand parsed;
  ASSERT_TRUE(parsed.ParseFromString(proto.SerializeAsString()));
  GripperCommand out;
  std::string why;
  ASSERT_TRUE(FromProto(parsed, &out, &why)) << why;
  EXPECT_EQ(out.phase, in.phase);
  EXPECT_EQ(out.approach_speed_m_s, in.approach_speed_m_s);
  EXPECT_EQ(out.v_tool_m_s, in.v_tool_m_s);
  EXPECT_EQ(out.v_gripper_m_s, in.v_gripper_m_s);
  EXPECT_EQ(out.finger_closing_m_s, in.finger_closing_m_s);
  EXPECT_EQ(out.roll_rad_s, in.roll_rad_s);
  EXPECT_EQ(out.repush_finger, in.repush_finger);
  EXPECT_EQ(out.repush_m_s, in.repush_m_s);
  EXPECT_EQ(out.stop, in.stop);
  EXPECT_EQ(out.flags, in.flags);
  EXPECT_EQ(out.finger_force_n, in.finger_force_n);
  EXPECT_EQ(out.desired_force_n, in.desired_force_n);
}

TEST(GraspConvert, BadGripperCommandsAreRejectedWithTheField) {
  v1::GripperCommand proto;
  ToProto(Sample(), &proto);
  GripperCommand out;
  out.desired_force_n = 42;
  std::string why;
  v1::GripperCommand bad = proto;
  bad.mutable_finger_force_n()->RemoveLast();
  EXPECT_FALSE(FromProto(bad, &out, &why));
  EXPECT_NE(why.find("GripperCommand.finger_force_n"), std::string::npos) << why;
  bad = proto;
  bad.set_v_gripper_m_s(std::nan(""));
  EXPECT_FALSE(FromProto(bad, &out, &why));
  EXPECT_NE(why.find("GripperCommand.v_gripper_m_s"), std::string::npos) << why;
  bad = proto;
  bad.set_repush_finger(2);
  EXPECT_FALSE(FromProto(bad, &out, &why));
  EXPECT_NE(why.find("GripperCommand.repush_finger"), std::string::npos) << why;
  bad = proto;
  bad.set_phase(static_cast<v1::FusionPhase>(77));
  EXPECT_FALSE(FromProto(bad, &out, &why));
  EXPECT_EQ(out.desired_force_n, 42);  // untouched
}

TEST(GraspConvert, PhaseEventRoundTripsAndLongReasonsAreRejected) {
  PhaseEvent in;
  in.from = FusionPhase::kGraspForce;
  in.to = FusionPhase::kMakeContact;
  in.reason.assign("contact lost: finger 2");
  in.time_ns = 123456789;
  v1::PhaseEvent proto;
  ToProto(in, &proto);
  PhaseEvent out;
  ASSERT_TRUE(FromProto(proto, &out));
  EXPECT_EQ(out.from, in.from);
  EXPECT_EQ(out.to, in.to);
  EXPECT_EQ(out.reason.view(), "contact lost: finger 2");
  EXPECT_EQ(out.time_ns, in.time_ns);
  proto.set_reason(std::string(64, 'x'));
  std::string why;
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("PhaseEvent.reason"), std::string::npos) << why;
}

TEST(GraspConvert, BothAreRegisteredWireTypes) {
  for (const char* name : {"GripperCommand", "PhaseEvent"}) {
    const io::WireType* type = io::FindWireType(name);
    ASSERT_NE(type, nullptr) << name;
    EXPECT_EQ(type->descriptor().full_name(), std::string("vtp.v1.") + name);
  }
  v1::GripperCommand proto;
  ToProto(Sample(), &proto);
  std::string why;
  EXPECT_TRUE(io::FindWireType("GripperCommand")->Validate(proto.SerializeAsString(), &why)) << why;
  proto.clear_finger_closing_m_s();
  EXPECT_FALSE(io::FindWireType("GripperCommand")->Validate(proto.SerializeAsString(), &why));
}

}  // namespace
}  // namespace vtp
