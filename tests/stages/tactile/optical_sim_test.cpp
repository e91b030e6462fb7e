#include "stages/sim/optical_sim.h"

#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

OpticalSimParams Noiseless() {
  OpticalSimParams p;
  p.noise_grey = 0;
  p.blur_px = 0;
  return p;
}

/// Δg moments of the image within `radius` of (cx, cy), over the background `empty`.
struct Moments {
  double sum = 0, x = 0, y = 0;
};
Moments MomentsNear(const GreyImage& image, const GreyImage& empty, double cx, double cy,
                    double radius) {
  Moments m;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (std::hypot(x - cx, y - cy) > radius) continue;
      const double d = image.at(x, y) - empty.at(x, y);
      m.sum += d;
      m.x += d * x;
      m.y += d * y;
    }
  }
  return m;
}

TEST(OpticalSimModel, SpotIntegralFollowsTheInverseCalibration) {
  OpticalSimParams p = Noiseless();
  OpticalSimModel model(p);
  GreyImage empty, image;
  OpticalTruth truth;
  model.Render(OpticalLoad{}, empty, truth);
  EXPECT_EQ(truth.max_force_element, -1);
  OpticalLoad load;
  load.elements[5].normal_n = 1.2;
  model.Render(load, image, truth);
  EXPECT_EQ(truth.max_force_element, 5);
  const auto& c = model.layout().centre_px(5);
  const Moments m = MomentsNear(image, empty, c.x(), c.y(), 13);
  // C_v ∫Δg dS = material⁻¹(F); with the default material, material⁻¹(1.2) = 1 + 0.3 / 1.1.
  const double pixel_area = p.sensor.pixel_size_m * p.sensor.pixel_size_m;
  const double p_n = p.sensor.c_v * m.sum * pixel_area;
  EXPECT_NEAR(p_n, 1.0 + 0.3 / 1.1, 0.001);
  EXPECT_NEAR(m.sum, model.SpotAreaPx2(1.2) * p.spot_grey, 0.001 * m.sum);
  EXPECT_NEAR(m.x / m.sum, c.x(), 0.02);
  EXPECT_NEAR(m.y / m.sum, c.y(), 0.02);
  EXPECT_NEAR(truth.elements[5].radius_px, std::sqrt(model.SpotAreaPx2(1.2) / M_PI), 1e-12);
}

TEST(OpticalSimModel, SpotMovesWithShearOverStiffnessAndBlurKeepsItsIntegral) {
  OpticalSimParams p = Noiseless();
  p.blur_px = 1.0;
  OpticalSimModel model(p);
  GreyImage empty, image;
  OpticalTruth truth;
  model.Render(OpticalLoad{}, empty, truth);
  OpticalLoad load;
  load.elements[0] = {1.0, 0.15, -0.09, 0, 0, false};
  model.Render(load, image, truth);
  const double dx_px = 0.15 / p.sensor.shear_stiffness_n_m / p.sensor.pixel_size_m;  // 1 px
  const double dy_px = -0.09 / p.sensor.shear_stiffness_n_m / p.sensor.pixel_size_m;
  const auto& c = model.layout().centre_px(0);
  EXPECT_NEAR(truth.elements[0].centre_x_px, c.x() + dx_px, 1e-9);
  const Moments m = MomentsNear(image, empty, c.x(), c.y(), 13);
  EXPECT_NEAR(m.x / m.sum, c.x() + dx_px, 0.02);
  EXPECT_NEAR(m.y / m.sum, c.y() + dy_px, 0.02);
  EXPECT_NEAR(m.sum, model.SpotAreaPx2(1.0) * p.spot_grey, 0.01 * m.sum);
}

TEST(OpticalSimModel, ScriptPhasesAndFootprint) {
  OpticalSimParams p;
  OpticalSimModel model(p);
  EXPECT_DOUBLE_EQ(model.script_period_s(), 2.0);
  OpticalLoad load;
  using Phase = OpticalTruth::Phase;
  EXPECT_EQ(model.ScriptedLoad(0.1, load), Phase::kRest);
  EXPECT_EQ(load.elements[0].normal_n, 0);
  EXPECT_EQ(model.ScriptedLoad(0.45, load), Phase::kPress);
  EXPECT_NEAR(load.elements[0].normal_n, 0.5 * p.peak_force_n, 1e-12);
  EXPECT_EQ(model.ScriptedLoad(0.8, load), Phase::kHold);
  EXPECT_NEAR(load.elements[0].normal_n, p.peak_force_n, 1e-12);
  // Ring 1 (34 px of an 80 px footprint) carries 1 − (34/80)² of the peak, ring 3 none.
  EXPECT_NEAR(load.elements[1].normal_n, p.peak_force_n * (1 - 0.425 * 0.425), 1e-12);
  EXPECT_EQ(load.elements[40].normal_n, 0);
  EXPECT_EQ(model.ScriptedLoad(1.15, load), Phase::kShear);
  EXPECT_NEAR(std::hypot(load.elements[0].shear_x_n, load.elements[0].shear_y_n),
              0.5 * p.peak_shear_n, 1e-12);
  EXPECT_NEAR(std::atan2(load.elements[0].shear_y_n, load.elements[0].shear_x_n),
              p.shear_direction_rad, 1e-12);
  EXPECT_EQ(model.ScriptedLoad(1.45, load), Phase::kSlip);
  EXPECT_TRUE(load.elements[0].slipping);
  EXPECT_NEAR(std::hypot(load.elements[0].slip_x_m, load.elements[0].slip_y_m),
              0.05 * p.slip_speed_m_s, 1e-12);
  EXPECT_EQ(model.ScriptedLoad(1.75, load), Phase::kRelease);
  EXPECT_FALSE(load.elements[0].slipping);
  EXPECT_EQ(model.ScriptedLoad(2.1, load), Phase::kRest);  // the next cycle
}

TEST(OpticalSimModel, SameSeedSameImagesOtherSeedOtherImages) {
  OpticalSimParams p;
  OpticalSimModel a(p), b(p);
  p.seed = 2;
  OpticalSimModel c(p);
  GreyImage ia, ib, ic;
  OpticalTruth ta, tb, tc;
  bool differs = false;
  for (int k = 0; k < 20; ++k) {
    const double t = 0.5 + 0.05 * k;
    a.Render(t, ia, ta);
    b.Render(t, ib, tb);
    c.Render(t, ic, tc);
    ASSERT_EQ(ia.pixels, ib.pixels) << "frame " << k;
    EXPECT_EQ(ta.elements[0].normal_n, tb.elements[0].normal_n);
    EXPECT_EQ(ta.elements[0].normal_n, tc.elements[0].normal_n);  // truth is not random
    differs = differs || ia.pixels != ic.pixels;
  }
  EXPECT_TRUE(differs);
}

TEST(OpticalSimParams, ValidateNamesTheField) {
  OpticalSimParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.spot_grey = 240;  // 20 + 10 + 240 > 255
  EXPECT_CONFIG_ERROR(ValidateParams(p), "spot_grey",
                      "spot_grey = 240: must be such that background_grey + background_ramp_grey "
                      "+ spot_grey <= 255");
  p = {};
  p.rate_hz = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rate_hz", "rate_hz = 0: must be finite and > 0 Hz");
  p = {};
  p.rate_hz = 2e5;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rate_hz",
                      "rate_hz = 2e+05: must be finite and <= 1e+05 Hz");
  p = {};
  p.slip_s = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "slip_s", "slip_s = -1: must be finite and >= 0 s");
  p = {};
  p.rest_s = p.press_s = p.hold_s = p.shear_s = p.slip_s = p.release_s = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rest_s", "the script's phases add up to more than 0 s");
  p = {};
  p.camera_id = 1LL << 32;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "camera_id", "must be in [0, 4294967295]");
  p = {};
  p.background_grey = 256;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "background_grey", "must be in [0, 255]");
  p = {};
  p.blur_px = 6;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "blur_px", "blur_px = 6: must be in [0, 5] px");
  p = {};
  p.footprint_radius_px = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "footprint_radius_px", "must be finite and > 0 px");
  p = {};
  p.sensor.count = 65;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "count", "count = 65: must be in [1, 64]");
}

TEST(OpticalSim, StageEmitsImagesAndTruthStampedWithTheClock) {
  OpticalSimParams p;
  p.rate_hz = 50;
  OpticalSim sim(p);
  EXPECT_EQ(sim.period_ns(), 20'000'000);
  testing::StageHarness h(sim, 16);  // images are 75 KiB: keep the rings small
  h.Watch<GreyImage>("images");
  h.Watch<OpticalTruth>("truth");
  for (int k = 0; k < 3; ++k) {
    h.SetTimeNs(1'000 + k * sim.period_ns());
    h.Process();
  }
  const auto images = h.Drain<GreyImage>("images");
  const auto truth = h.Drain<OpticalTruth>("truth");
  ASSERT_EQ(images.size(), 3u);
  ASSERT_EQ(truth.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(images[k].origin_ns, 1'000 + k * sim.period_ns());
    EXPECT_EQ(images[k].seq, static_cast<std::uint64_t>(k));
    EXPECT_EQ(images[k].payload.width, 320);
    EXPECT_EQ(images[k].payload.height, 240);
    EXPECT_EQ(truth[k].origin_ns, images[k].origin_ns);
    EXPECT_EQ(truth[k].payload.count, 41);
    EXPECT_EQ(truth[k].payload.phase, OpticalTruth::Phase::kRest);
  }
}

}  // namespace
}  // namespace vtp
