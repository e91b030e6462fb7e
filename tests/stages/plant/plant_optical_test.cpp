// PlantOptical (a PlantSim finger's contact as the optical sensor's per-element load and
// image) and OpticalContacts (the sensor's forces and flags as a ContactSet and events).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/plant/plant_optical.h"
#include "stages/tactile/optical_contacts.h"
#include "stages/tactile/optical_three_axis.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

PlantOpticalParams FlatSensor() {
  PlantOpticalParams p;
  p.optical.sensor.dome_radius_px = 0;
  p.optical.noise_grey = 0;
  return p;
}

/// A vertical line contact through the pad's centre, 55 mm long, `force_n`.
PlantContactTruth LineAtPadCentre(double force_n, double dx_m = 0) {
  PlantContactTruth c;
  c.in_contact = true;
  c.normal_force_n = force_n;
  c.x_m = 0.0375 + dx_m;
  c.y_m = 0.0375;
  c.orientation_rad = M_PI / 2;
  c.line_length_m = 0.055;
  return c;
}

TEST(PlantOptical, LineLoadsTheFeelersUnderItWithTheWholeForceAndShear) {
  PlantOptical stage(FlatSensor());
  stage.Start();
  OpticalLoad load;
  stage.LoadFor(LineAtPadCentre(1.0), Eigen::Vector2d(0, 0.3), load);
  const OpticalLayout layout(FlatSensor().optical.sensor);
  double sum = 0, shear = 0;
  int loaded = 0;
  for (int i = 0; i < layout.count(); ++i) {
    const auto& e = load.elements[static_cast<std::size_t>(i)];
    sum += e.normal_n;
    shear += e.shear_y_n;
    if (e.normal_n > 0) {
      ++loaded;
      // Within the footprint's half-width (1.41 mm at 1 N) of the line, x = the centre.
      const double dx_m = 5e-5 * (layout.centre_px(i).x() - 159.5);
      EXPECT_LT(std::abs(dx_m), 0.002 * std::sqrt(0.5) + 1e-9) << i;
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(shear, 0.3, 1e-12);
  EXPECT_GE(loaded, 5);
  EXPECT_LT(loaded, layout.count() / 2);
  // A contact that misses the sensor (30 mm to the side) loads nothing.
  stage.LoadFor(LineAtPadCentre(1.0, 0.03), Eigen::Vector2d::Zero(), load);
  for (const auto& e : load.elements) EXPECT_EQ(e.normal_n, 0);
}

TEST(PlantOptical, RenderedImageGivesTheContactForceBackThroughTheEstimator) {
  PlantOpticalParams p = FlatSensor();
  p.every = 1;
  PlantOptical stage(p);
  testing::StageHarness h(stage);
  h.Watch<GreyImage>("images");
  h.Watch<OpticalTruth>("optical_truth");
  OpticalThreeAxisParams ep;
  ep.sensor = p.optical.sensor;
  ep.contact_force_n = 0.03;
  OpticalThreeAxisEstimator estimator(ep);
  PlantTruth t;
  for (int k = 0; k < 30; ++k) {  // 10 unloaded frames for the baseline, then 1 N
    t.time_s = 0.004 * k;
    t.contacts[0] = k < 10 ? PlantContactTruth{} : LineAtPadCentre(1.0);
    h.Feed("truth", t, static_cast<std::int64_t>(4e6) * k);
    h.Process();
  }
  const auto images = h.Drain<GreyImage>("images");
  ASSERT_EQ(images.size(), 30u);
  OpticalForces out;
  for (std::size_t k = 0; k < images.size(); ++k) {
    ASSERT_TRUE(estimator.Update(images[k].payload, images[k].origin_ns, out));
  }
  EXPECT_NEAR(out.total_normal_n, 1.0, 0.05);
}

TEST(PlantOptical, BadParametersNameTheFieldAndRule) {
  PlantOpticalParams p = FlatSensor();
  EXPECT_NO_THROW(ValidateParams(p));
  p.finger = 2;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "finger", "finger = 2: must be 0 (left) or 1 (right)");
  EXPECT_CONFIG_ERROR(PlantOptical{p}, "finger", "must be 0 (left) or 1 (right)");
  p = FlatSensor();
  p.every = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "every", "every = 0: must be >= 1");
  p = FlatSensor();
  p.cols = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rows", "such that rows and cols are >= 1");
  p = FlatSensor();
  p.feeler_travel_m = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "feeler_travel_m", "must be finite and > 0 m");
  p = FlatSensor();
  p.offset_y_m = std::numeric_limits<double>::infinity();
  EXPECT_CONFIG_ERROR(ValidateParams(p), "offset_y_m", "must be finite");
}

TEST(OpticalContacts, SumsTheLoadedElementsAndTurnsFlagEdgesIntoEvents) {
  OpticalContactsParams p;
  p.sensor.dome_radius_px = 0;
  OpticalContactBuilder builder(p);
  OpticalForces f;
  f.count = 41;
  f.sensor_id = 1;
  ContactSet set;
  OpticalContactEventBuffer events;
  builder.Update(f, set, events);
  EXPECT_EQ(events.size(), 0);  // nothing touches
  EXPECT_EQ(set.count, 0);
  f.elements[0].force_n.z() = 0.3;
  f.elements[0].centroid_x_px = 160;
  f.elements[0].centroid_y_px = 120;
  f.elements[1].force_n.z() = 0.1;
  f.elements[1].centroid_x_px = 200;
  f.elements[1].centroid_y_px = 120;
  f.elements[2].force_n.z() = 0.01;  // below min_element_force_n: noise, not a spot
  f.flags = kFlagTouch | kFlagSlip;
  builder.Update(f, set, events);
  ASSERT_EQ(events.size(), 2);
  EXPECT_EQ(events[0].kind, TactileEvent::Kind::kContactMade);
  EXPECT_EQ(events[1].kind, TactileEvent::Kind::kSlipStarted);
  EXPECT_EQ(events[1].sensor_id, 1u);
  ASSERT_EQ(set.count, 1);
  EXPECT_NEAR(set.contacts[0].force_n, 0.4, 1e-12);
  EXPECT_NEAR(set.contacts[0].x_m, 5e-5 * (0.3 * 160 + 0.1 * 200) / 0.4, 1e-12);
  EXPECT_EQ(set.contacts[0].taxels, 2);
  EXPECT_EQ(set.contacts[0].phi_rad, 0);  // flat sensor
  f.flags = kFlagTouch | kFlagOver;
  builder.Update(f, set, events);
  ASSERT_EQ(events.size(), 2);
  EXPECT_EQ(events[0].kind, TactileEvent::Kind::kSlipEnded);
  EXPECT_EQ(events[1].kind, TactileEvent::Kind::kOver);
  for (auto& e : f.elements) e.force_n.setZero();
  f.flags = 0;
  builder.Update(f, set, events);
  ASSERT_EQ(events.size(), 1);
  EXPECT_EQ(events[0].kind, TactileEvent::Kind::kContactBroken);
  EXPECT_EQ(set.count, 0);
}

}  // namespace
}  // namespace vtp
