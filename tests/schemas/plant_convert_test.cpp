#include "schemas/plant_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/schemas/round_trip.h"

namespace vtp {
namespace {

using testing::RoundTrip;

PlantTruth SomeTruth() {
  PlantTruth t;
  t.time_s = 2.5;
  t.X_WT.translation_m = Eigen::Vector3d(0, 0, 0.12);
  t.X_WO.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
  t.X_WO.translation_m = Eigen::Vector3d(0.001, 0, 0.05);
  t.opening_m = 0.041;
  t.object_state = PlantObjectState::kSliding;
  t.object_mass_kg = 0.12;
  t.crushed = true;
  for (int i = 0; i < 2; ++i) {
    PlantContactTruth& c = t.contacts[static_cast<std::size_t>(i)];
    c.in_contact = true;
    c.penetration_m = 1e-4 * (i + 1);
    c.normal_force_n = 1.5 + i;
    c.x_m = 0.002 * i;
    c.y_m = -0.001;
    c.orientation_rad = 0.3;
    c.line_length_m = 0.02;
    c.area_m2 = 3e-5;
    c.slipping = i == 1;
    c.wall_deflection_m = 2e-4;
    c.position_W = Eigen::Vector3d(i ? 0.02 : -0.02, 0, 0.05);
    c.normal_W = Eigen::Vector3d(i ? -1 : 1, 0, 0);
    c.force_W = Eigen::Vector3d(i ? -1.5 : 1.5, 0, 0.2);
  }
  t.ft_force_n = Eigen::Vector3d(0.1, -0.2, 0.3);
  t.ft_torque_n_m = Eigen::Vector3d(0.01, 0.02, -0.03);
  return t;
}

TEST(PlantConvert, PlantCommandRoundTripsAndRejectsNonFinite) {
  const PlantCommand out = RoundTrip<PlantCommand, v1::PlantCommand>({-0.004});
  EXPECT_EQ(out.v_gripper_m_s, -0.004);
  v1::PlantCommand proto;
  proto.set_v_gripper_m_s(NAN);
  PlantCommand bad{0.5};
  std::string why;
  EXPECT_FALSE(FromProto(proto, &bad, &why));
  EXPECT_NE(why.find("PlantCommand.v_gripper_m_s"), std::string::npos) << why;
  EXPECT_EQ(bad.v_gripper_m_s, 0.5);
}

TEST(PlantConvert, PlantTruthRoundTripsBothFingersAndTheFtReading) {
  const PlantTruth in = SomeTruth();
  const PlantTruth out = RoundTrip<PlantTruth, v1::PlantTruth>(in);
  EXPECT_EQ(out.time_s, 2.5);
  EXPECT_EQ(out.X_WT.translation_m, in.X_WT.translation_m);
  EXPECT_EQ(out.X_WO.rotation.coeffs(), in.X_WO.rotation.coeffs());
  EXPECT_EQ(out.X_WO.translation_m, in.X_WO.translation_m);
  EXPECT_EQ(out.opening_m, 0.041);
  EXPECT_EQ(out.object_state, PlantObjectState::kSliding);
  EXPECT_EQ(out.object_mass_kg, 0.12);
  EXPECT_TRUE(out.crushed);
  for (int i = 0; i < 2; ++i) {
    const PlantContactTruth& a = in.contacts[i];
    const PlantContactTruth& b = out.contacts[i];
    EXPECT_EQ(b.in_contact, a.in_contact);
    EXPECT_EQ(b.penetration_m, a.penetration_m);
    EXPECT_EQ(b.normal_force_n, a.normal_force_n);
    EXPECT_EQ(b.x_m, a.x_m);
    EXPECT_EQ(b.y_m, a.y_m);
    EXPECT_EQ(b.orientation_rad, a.orientation_rad);
    EXPECT_EQ(b.line_length_m, a.line_length_m);
    EXPECT_EQ(b.area_m2, a.area_m2);
    EXPECT_EQ(b.slipping, a.slipping);
    EXPECT_EQ(b.wall_deflection_m, a.wall_deflection_m);
    EXPECT_EQ(b.position_W, a.position_W);
    EXPECT_EQ(b.normal_W, a.normal_W);
    EXPECT_EQ(b.force_W, a.force_W);
  }
  EXPECT_EQ(out.ft_force_n, in.ft_force_n);
  EXPECT_EQ(out.ft_torque_n_m, in.ft_torque_n_m);
}

TEST(PlantConvert, PlantTruthRejectsMalformedNamingTheField) {
  v1::PlantTruth proto;
  ToProto(SomeTruth(), &proto);
  PlantTruth out;
  out.time_s = -1;
  std::string why;
  proto.mutable_contacts()->RemoveLast();
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "PlantTruth.contacts: 1 entries, must have 2 (left, right)");

  ToProto(SomeTruth(), &proto);
  proto.mutable_contacts(1)->set_normal_force_n(INFINITY);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "PlantTruth.contacts[1].normal_force_n: is inf, must be finite");

  ToProto(SomeTruth(), &proto);
  proto.mutable_contacts(0)->mutable_force_w_n()->set_z(NAN);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "PlantTruth.contacts[0].force_w_n: not finite");

  ToProto(SomeTruth(), &proto);
  proto.set_object_state(static_cast<v1::PlantObjectState>(5));
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_EQ(why, "PlantTruth.object_state: unknown value 5");

  ToProto(SomeTruth(), &proto);
  proto.mutable_x_wo()->mutable_rotation()->set_w(0.5);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("PlantTruth.x_wo: rotation quaternion has norm"), std::string::npos) << why;
  EXPECT_EQ(out.time_s, -1);  // untouched
}

}  // namespace
}  // namespace vtp
