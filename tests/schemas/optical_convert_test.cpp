#include "schemas/optical_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "tests/schemas/round_trip.h"

namespace vtp {
namespace {

using testing::RoundTrip;

OpticalForces SomeForces(int n) {
  OpticalForces f;
  f.sensor_id = 4;
  f.count = n;
  f.baseline_ready = true;
  f.flags = kFlagTouch | kFlagSlip;
  f.max_force_element = n - 1;
  f.repush_direction_S = Eigen::Vector3d(0, 0.6, 0.8);
  f.total_normal_n = 2.5;
  f.stiffness = StiffnessClass::kSoft;
  for (int i = 0; i < n; ++i) {
    OpticalForces::Element& e = f.elements[static_cast<std::size_t>(i)];
    e.integrated_grey = 1e-6 * i;
    e.linear_force_n = 0.1 * i;
    e.contact_pixels = 10 + i;
    e.centroid_x_px = 30.5 + i;
    e.centroid_y_px = 40.25;
    e.displacement_x_px = 0.5;
    e.displacement_y_px = -0.25;
    e.displacement_x_m = 5e-6;
    e.displacement_y_m = -2.5e-6;
    e.velocity_x_m_s = 1e-4;
    e.velocity_y_m_s = -2e-4;
    e.force_n = Eigen::Vector3d(0.01, -0.02, 0.1 * i);
    e.flags = i % 2 == 0 ? kFlagTouch : kFlagTouch | kFlagOver;
  }
  return f;
}

TEST(OpticalConvert, OpticalForcesRoundTripsUpToCapacity) {
  for (const int n : {0, 3, kMaxOpticalElements}) {
    const OpticalForces in = SomeForces(n);
    const auto out =
        std::make_unique<OpticalForces>(RoundTrip<OpticalForces, v1::OpticalForces>(in));
    EXPECT_EQ(out->sensor_id, 4u);
    ASSERT_EQ(out->count, n);
    EXPECT_TRUE(out->baseline_ready);
    EXPECT_EQ(out->flags, in.flags);
    EXPECT_EQ(out->max_force_element, n - 1);
    EXPECT_EQ(out->repush_direction_S, in.repush_direction_S);
    EXPECT_EQ(out->total_normal_n, 2.5);
    EXPECT_EQ(out->stiffness, StiffnessClass::kSoft);
    for (int i = 0; i < n; ++i) {
      const OpticalForces::Element& a = in.elements[i];
      const OpticalForces::Element& b = out->elements[i];
      EXPECT_EQ(b.integrated_grey, a.integrated_grey);
      EXPECT_EQ(b.linear_force_n, a.linear_force_n);
      EXPECT_EQ(b.contact_pixels, a.contact_pixels);
      EXPECT_EQ(b.centroid_x_px, a.centroid_x_px);
      EXPECT_EQ(b.centroid_y_px, a.centroid_y_px);
      EXPECT_EQ(b.displacement_x_px, a.displacement_x_px);
      EXPECT_EQ(b.displacement_y_px, a.displacement_y_px);
      EXPECT_EQ(b.displacement_x_m, a.displacement_x_m);
      EXPECT_EQ(b.displacement_y_m, a.displacement_y_m);
      EXPECT_EQ(b.velocity_x_m_s, a.velocity_x_m_s);
      EXPECT_EQ(b.velocity_y_m_s, a.velocity_y_m_s);
      EXPECT_EQ(b.force_n, a.force_n);
      EXPECT_EQ(b.flags, a.flags);
    }
    if (n < kMaxOpticalElements) {
      EXPECT_EQ(out->elements[n].force_n, Eigen::Vector3d::Zero());
    }
  }
}

TEST(OpticalConvert, OpticalForcesRejectsMalformedNamingTheElement) {
  v1::OpticalForces proto;
  ToProto(SomeForces(3), &proto);
  auto out = std::make_unique<OpticalForces>();
  out->sensor_id = 9;
  std::string why;
  proto.mutable_elements(2)->set_flags(1u << 7);
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "OpticalForces.elements[2].flags: unknown bits in 128 (defined: 0..4)");

  ToProto(SomeForces(3), &proto);
  proto.mutable_elements(1)->set_velocity_y_m_s(NAN);
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "OpticalForces.elements[1].velocity_y_m_s: is nan, must be finite");

  ToProto(SomeForces(3), &proto);
  proto.set_max_force_element(3);
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "OpticalForces.max_force_element: 3, must be -1 or below the 3 elements");

  ToProto(SomeForces(3), &proto);
  proto.set_stiffness(static_cast<v1::StiffnessClass>(3));
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "OpticalForces.stiffness: unknown value 3");

  ToProto(SomeForces(kMaxOpticalElements), &proto);
  proto.add_elements();
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "OpticalForces.elements: 65 entries, at most 64");
  EXPECT_EQ(out->sensor_id, 9u);  // untouched
}

TEST(OpticalConvert, OpticalTruthRoundTripsEveryPhase) {
  for (int phase = 0; phase <= static_cast<int>(OpticalTruth::Phase::kRelease); ++phase) {
    OpticalTruth in;
    in.phase = static_cast<OpticalTruth::Phase>(phase);
    in.count = 2;
    in.max_force_element = 1;
    in.elements[0] = {0.5, 0.1, -0.05, 30, 40, 3.5, false};
    in.elements[1] = {1.5, 0.3, -0.15, 64, 40, 6.25, true};
    const auto out = std::make_unique<OpticalTruth>(RoundTrip<OpticalTruth, v1::OpticalTruth>(in));
    EXPECT_EQ(out->phase, in.phase);
    ASSERT_EQ(out->count, 2);
    EXPECT_EQ(out->max_force_element, 1);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(out->elements[i].normal_n, in.elements[i].normal_n);
      EXPECT_EQ(out->elements[i].shear_x_n, in.elements[i].shear_x_n);
      EXPECT_EQ(out->elements[i].shear_y_n, in.elements[i].shear_y_n);
      EXPECT_EQ(out->elements[i].centre_x_px, in.elements[i].centre_x_px);
      EXPECT_EQ(out->elements[i].centre_y_px, in.elements[i].centre_y_px);
      EXPECT_EQ(out->elements[i].radius_px, in.elements[i].radius_px);
      EXPECT_EQ(out->elements[i].slipping, in.elements[i].slipping);
    }
    EXPECT_EQ(out->elements[2].radius_px, 0);
  }
}

TEST(OpticalConvert, OpticalTruthRejectsMalformed) {
  v1::OpticalTruth proto;
  proto.set_phase(static_cast<v1::OpticalTruth::Phase>(6));
  auto out = std::make_unique<OpticalTruth>();
  std::string why;
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "OpticalTruth.phase: unknown value 6");
  proto.set_phase(v1::OpticalTruth::PHASE_HOLD);
  proto.add_elements()->set_radius_px(-1);
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_EQ(why, "OpticalTruth.elements[0].radius_px: -1.000000, must be >= 0");
  proto.mutable_elements(0)->set_radius_px(2);
  proto.set_max_force_element(-2);
  EXPECT_FALSE(FromProto(proto, out.get(), &why));
  EXPECT_NE(why.find("OpticalTruth.max_force_element: -2"), std::string::npos) << why;
  proto.set_max_force_element(-1);  // nothing touches
  EXPECT_TRUE(FromProto(proto, out.get(), &why)) << why;
  EXPECT_EQ(out->count, 1);
}

}  // namespace
}  // namespace vtp
