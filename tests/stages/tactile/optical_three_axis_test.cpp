#include "stages/tactile/optical_three_axis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/params.h"
#include "stages/builtin_catalog.h"
#include "stages/sim/optical_sim.h"
#include "stages/tactile/optical_contacts.h"
#include "stages/tactile/optical_forces_sink.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

using ::testing::HasSubstr;

constexpr std::int64_t kFrameNs = 10'000'000;  // 100 Hz

/// The simulator and the estimator with the same sensor, stepped frame by frame.
struct Rig {
  explicit Rig(OpticalSimParams sp = {}, OpticalThreeAxisParams ep = {})
      : sim_params(sp), est_params(ep), sim(sim_params), estimator(est_params) {
    ValidateParams(sim_params);
    ValidateParams(est_params);
  }
  const OpticalForces& Step(const OpticalLoad& load) {
    sim.Render(load, image, truth);
    EXPECT_TRUE(estimator.Update(image, t_ns, forces));
    t_ns += kFrameNs;
    return forces;
  }
  void Baseline() {
    for (std::int64_t i = 0; i < est_params.baseline_frames; ++i) Step(OpticalLoad{});
    EXPECT_TRUE(estimator.baseline_ready());
  }
  int count() const { return estimator.layout().count(); }
  const OpticalForces::Element& element(int i) const {
    return forces.elements[static_cast<std::size_t>(i)];
  }

  OpticalSimParams sim_params;
  OpticalThreeAxisParams est_params;
  OpticalSimModel sim;
  OpticalThreeAxisEstimator estimator;
  GreyImage image;
  OpticalTruth truth;
  OpticalForces forces;
  std::int64_t t_ns = 0;
};

OpticalLoad Uniform(int count, double normal_n, double shear_n = 0, double angle_rad = 0) {
  OpticalLoad load;
  for (int i = 0; i < count; ++i) {
    auto& e = load.elements[static_cast<std::size_t>(i)];
    e.normal_n = normal_n;
    e.shear_x_n = shear_n * std::cos(angle_rad);
    e.shear_y_n = shear_n * std::sin(angle_rad);
  }
  return load;
}

// ---- the material function and the layout ------------------------------------------

TEST(OpticalMaterialFunction, EvaluatesInvertsAndExtends) {
  const OpticalMaterialFunction f = OpticalMaterialFunction::Parse("0:0, 1:2, 3:3", "f");
  EXPECT_EQ(f.size(), 3);
  EXPECT_DOUBLE_EQ(f.Eval(0.5), 1.0);
  EXPECT_DOUBLE_EQ(f.Eval(2.0), 2.5);
  EXPECT_DOUBLE_EQ(f.Eval(5.0), 4.0);    // last segment extended
  EXPECT_DOUBLE_EQ(f.Eval(-1.0), -2.0);  // first segment extended
  for (double x : {0.0, 0.3, 1.0, 2.2, 7.0}) EXPECT_NEAR(f.Inverse(f.Eval(x)), x, 1e-12);
}

TEST(OpticalMaterialFunction, RejectsMalformedBreakpointsNamingTheField) {
  for (const char* bad :
       {"", "0:0", "1:1, 2:2", "0:0, 1", "0:0, 1:x", "0:0, 2:1, 1:2", "0:0, 1:1, 2:1"}) {
    SCOPED_TRACE(bad);
    try {
      OpticalMaterialFunction::Parse(bad, "material_breakpoints");
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "material_breakpoints");
    }
  }
}

TEST(OpticalLayout, RingsOf41AreOnePlusEightPlusSixteenPlusSixteen) {
  OpticalSensorParams p;
  const OpticalLayout layout(p);
  ASSERT_EQ(layout.count(), 41);
  int per_ring[4] = {0, 0, 0, 0};
  const Eigen::Vector2d centre(p.centre_x_px, p.centre_y_px);
  for (int i = 0; i < layout.count(); ++i) {
    const double r = (layout.centre_px(i) - centre).norm() / p.spacing_px;
    ASSERT_NEAR(r, std::round(r), 1e-9);
    ++per_ring[static_cast<int>(std::round(r))];
    EXPECT_NEAR(layout.normal_S(i).norm(), 1.0, 1e-12);
  }
  EXPECT_EQ(per_ring[0], 1);
  EXPECT_EQ(per_ring[1], 8);
  EXPECT_EQ(per_ring[2], 16);
  EXPECT_EQ(per_ring[3], 16);
  EXPECT_EQ(layout.normal_S(0), Eigen::Vector3d::UnitZ());
  // Element 1 is on ring 1 along +x: its normal leans toward +x by asin(34 / 120).
  EXPECT_NEAR(layout.normal_S(1).x(), 34.0 / 120.0, 1e-12);
  EXPECT_NEAR(layout.normal_S(1).y(), 0.0, 1e-12);
}

TEST(OpticalLayout, HexAndGrid) {
  OpticalSensorParams p;
  p.layout = "hex";
  p.count = 7;
  p.spacing_px = 30;
  const OpticalLayout hex(p);
  for (int i = 1; i < 7; ++i) {
    EXPECT_NEAR((hex.centre_px(i) - hex.centre_px(0)).norm(), 30, 1e-9);
  }
  EXPECT_NEAR(hex.MinDistancePx(), 30, 1e-9);
  p.layout = "grid";
  p.count = 6;
  p.dome_radius_px = 0;
  const OpticalLayout grid(p);  // 3 columns, 2 rows, centred
  EXPECT_NEAR(grid.centre_px(0).x(), p.centre_x_px - 30, 1e-9);
  EXPECT_NEAR(grid.centre_px(5).y(), p.centre_y_px + 15, 1e-9);
  EXPECT_EQ(grid.normal_S(5), Eigen::Vector3d::UnitZ());
}

TEST(OpticalThreeAxisParams, DefaultsValidateAndBadValuesNameTheirField) {
  OpticalThreeAxisParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.roi_radius_px = 14;  // ring 1 elements are 26 px apart
  EXPECT_CONFIG_ERROR(ValidateParams(p), "roi_radius_px",
                      "roi_radius_px = 14: must be at most half the smallest distance between "
                      "element centres");
  p = {};
  p.roi_radius_px = 0.5;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "roi_radius_px",
                      "roi_radius_px = 0.5: must be finite and >= 1 px");
  p = {};
  p.sensor.centre_x_px = 110;  // the leftmost element is at x = 8, its ROI reaches -5
  EXPECT_CONFIG_ERROR(ValidateParams(p), "roi_radius_px",
                      "every element's region of interest lies inside the image");
  p = {};
  p.shear_reference = "somewhere";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "shear_reference",
                      "shear_reference = \"somewhere\": must be one of: touch, layout");
  p = {};
  p.over_force_n = 0.4;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "over_force_n",
                      "over_force_n = 0.4: must be finite and > touch_force_n (0.5)");
  p = {};
  p.touch_force_n = 0.05;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "touch_force_n",
                      "touch_force_n = 0.05: must be finite and >= contact_force_n (0.1)");
  p = {};
  p.sensor_id = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "sensor_id", "sensor_id = -1: must be in [0, 4294967295]");
  p = {};
  p.baseline_frames = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "baseline_frames", "must be in [1, 100000]");
  p = {};
  p.grey_threshold = 255;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "grey_threshold", "must be finite and < 255");
  p = {};
  p.slip_sample_period_s = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "slip_sample_period_s", "must be finite and >= 0 s");
  p = {};
  p.sensor.layout = "spiral";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "layout",
                      "layout = \"spiral\": must be one of: rings, hex, grid");
  p = {};
  p.sensor.spacing_px = 50;  // the outer ring leaves the 240-row image
  p.sensor.dome_radius_px = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "spacing_px",
                      "spacing_px = 50: must be small enough that every element centre lies "
                      "inside the image");
  p = {};
  p.sensor.dome_radius_px = 60;  // the outer rings lie beyond it
  EXPECT_CONFIG_ERROR(ValidateParams(p), "dome_radius_px",
                      "dome_radius_px = 60: must be 0 (flat) or large enough that every element "
                      "lies within the dome's rim");
  p = {};
  p.sensor.image_width_px = 400;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "image_width_px",
                      "image_width_px = 400: must be such that image_width_px·image_height_px <= "
                      "320·240");
  p = {};
  p.sensor.image_height_px = 4;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "image_height_px", "image_height_px = 4: must be >= 8 px");
  p = {};
  p.sensor.count = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "count", "count = 0: must be in [1, 64]");
  p = {};
  p.sensor.pixel_size_m = 0.01;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "pixel_size_m", "must be finite and < 0.01 m");
  p = {};
  p.sensor.c_v = std::numeric_limits<double>::infinity();  // rejected since the rules moved
  EXPECT_CONFIG_ERROR(ValidateParams(p), "c_v", "c_v = inf: must be finite and > 0");
  p = {};
  p.sensor.material_breakpoints = "0:0, 1:-1";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "material_breakpoints", "strictly increasing in P and F");
}

TEST(OpticalContactsParams, SensorRulesTravelWithTheSensor) {
  OpticalContactsParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.min_element_force_n = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "min_element_force_n",
                      "min_element_force_n = 0: must be finite and > 0 N");
  EXPECT_CONFIG_ERROR(OpticalContactBuilder builder(p), "min_element_force_n", "> 0 N");
  p = {};
  p.sensor.count = 65;
  EXPECT_CONFIG_ERROR(OpticalContactBuilder builder(p), "count", "count = 65: must be in [1, 64]");
}

TEST(OpticalForcesSinkParams, RejectsNegativePrintEvery) {
  EXPECT_NO_THROW(ValidateParams(OpticalForcesSinkParams{0}));
  EXPECT_CONFIG_ERROR(ValidateParams(OpticalForcesSinkParams{-1}), "print_every",
                      "print_every = -1: must be >= 0");
}

// ---- accuracy against the simulator ------------------------------------------------

TEST(OpticalThreeAxisEstimator, NormalForceWithin3PercentOverARangeOfLoads) {
  Rig rig;
  rig.Baseline();
  double worst = 0;
  for (double f : {0.15, 0.3, 0.5, 0.8, 1.0, 1.4, 1.8, 2.2, 2.6}) {
    rig.Step(OpticalLoad{});  // break contact between loads
    // Each element a little different, so that neighbours do not share an error.
    OpticalLoad load;
    for (int i = 0; i < rig.count(); ++i) {
      load.elements[static_cast<std::size_t>(i)].normal_n = f * (1 + 0.002 * i);
    }
    rig.Step(load);
    for (int i = 0; i < rig.count(); ++i) {
      const double truth = rig.truth.elements[static_cast<std::size_t>(i)].normal_n;
      const double error = std::abs(rig.element(i).force_n.z() - truth) / truth;
      worst = std::max(worst, error);
      EXPECT_LT(error, 0.03) << "element " << i << " at " << truth << " N";
    }
  }
  std::printf("normal force: worst relative error %.2f %% (0.15..2.6 N, 41 elements)\n",
              100 * worst);
}

TEST(OpticalThreeAxisEstimator, ShearDirectionWithin3DegreesAllRound) {
  Rig rig;
  rig.Baseline();
  // 0.1 N moves a spot by 0.67 px, 0.3 N by 2 px (shear_stiffness 3000 N/m, 50 µm px).
  for (double shear_n : {0.1, 0.3}) {
    double worst_deg = 0, worst_magnitude = 0;
    for (int deg = 0; deg < 360; deg += 15) {
      const double angle = deg * M_PI / 180;
      rig.Step(OpticalLoad{});
      rig.Step(Uniform(rig.count(), 1.0));  // contact made: the shear reference
      rig.Step(Uniform(rig.count(), 1.0, shear_n, angle));
      for (int i = 0; i < rig.count(); ++i) {
        const Eigen::Vector3d& f = rig.element(i).force_n;
        const double error_deg =
            std::abs(std::remainder(std::atan2(f.y(), f.x()) - angle, 2 * M_PI)) * 180 / M_PI;
        const double magnitude_error = std::abs(std::hypot(f.x(), f.y()) - shear_n) / shear_n;
        worst_deg = std::max(worst_deg, error_deg);
        worst_magnitude = std::max(worst_magnitude, magnitude_error);
        EXPECT_LT(error_deg, 3.0) << "element " << i << " at " << deg << " deg";
        EXPECT_LT(magnitude_error, 0.05) << "element " << i << " at " << deg << " deg";
      }
    }
    std::printf("shear %.1f N: worst direction error %.2f deg, worst magnitude error %.2f %%\n",
                shear_n, worst_deg, 100 * worst_magnitude);
  }
}

TEST(OpticalThreeAxisEstimator, LayoutReferenceMeasuresShearFromTheNominalCentre) {
  OpticalThreeAxisParams ep;
  ep.shear_reference = "layout";
  Rig rig({}, ep);
  rig.Baseline();
  rig.Step(Uniform(rig.count(), 1.0, 0.2, M_PI / 2));  // sheared from the first frame
  for (int i = 0; i < rig.count(); ++i) {
    EXPECT_NEAR(rig.element(i).force_n.y(), 0.2, 0.01) << i;
    EXPECT_NEAR(rig.element(i).force_n.x(), 0.0, 0.01) << i;
    EXPECT_NEAR(rig.element(i).displacement_y_m, 0.2 / 3000, 4e-6) << i;
  }
}

OpticalLoad Slid(int count, double normal_n, double slip_m) {
  OpticalLoad load = Uniform(count, normal_n);
  for (int i = 0; i < count; ++i) load.elements[static_cast<std::size_t>(i)].slip_x_m = slip_m;
  return load;
}

TEST(OpticalThreeAxisEstimator, SlipWhenTheCentroidMovesFasterThanDrPerFrame) {
  // dr = 4 µm is 0.08 px; the centroid's frame-to-frame noise is about 0.006 px rms, so
  // 2 µm and 6 µm per frame are each some six standard deviations from the threshold.
  Rig rig;
  rig.Baseline();
  rig.Step(Uniform(rig.count(), 1.0));
  rig.Step(Uniform(rig.count(), 1.0));
  EXPECT_EQ(rig.forces.flags & kFlagSlip, 0u);
  double x_m = 0;
  for (int k = 0; k < 5; ++k) {  // 2 µm per frame: creep, not slip
    rig.Step(Slid(rig.count(), 1.0, x_m += 2e-6));
    EXPECT_EQ(rig.forces.flags & kFlagSlip, 0u) << "frame " << k;
    for (int i = 0; i < rig.count(); ++i) EXPECT_EQ(rig.element(i).flags & kFlagSlip, 0u) << i;
  }
  for (int k = 0; k < 5; ++k) {  // 6 µm per frame: slip on every element
    rig.Step(Slid(rig.count(), 1.0, x_m += 6e-6));
    EXPECT_NE(rig.forces.flags & kFlagSlip, 0u) << "frame " << k;
    double mean_m_s = 0;
    for (int i = 0; i < rig.count(); ++i) {
      EXPECT_NE(rig.element(i).flags & kFlagSlip, 0u) << i;
      EXPECT_NEAR(rig.element(i).velocity_x_m_s, 6e-4, 0.25 * 6e-4) << i;
      mean_m_s += rig.element(i).velocity_x_m_s / rig.count();
    }
    EXPECT_NEAR(mean_m_s, 6e-4, 0.05 * 6e-4);
  }
  rig.Step(Slid(rig.count(), 1.0, x_m));  // stopped: slip ends
  EXPECT_EQ(rig.forces.flags & kFlagSlip, 0u);
}

TEST(OpticalThreeAxisEstimator, SlipSamplePeriodMakesTheThresholdASpeed) {
  // dr / 0.02 s = 0.2 mm/s; at 100 Hz that is 2 µm per frame.
  OpticalThreeAxisParams ep;
  ep.slip_sample_period_s = 0.02;
  Rig rig({}, ep);
  rig.Baseline();
  rig.Step(Uniform(rig.count(), 1.0));
  rig.Step(Slid(rig.count(), 1.0, 3.5e-6));  // per frame: above 2 µm, below dr
  EXPECT_NE(rig.forces.flags & kFlagSlip, 0u);
  rig.Step(Slid(rig.count(), 1.0, 4e-6));  // 0.5 µm
  EXPECT_EQ(rig.forces.flags & kFlagSlip, 0u);
}

TEST(OpticalThreeAxisEstimator, FlagsSearchMoveTouchOver) {
  Rig rig;
  rig.Baseline();
  EXPECT_EQ(rig.Step(OpticalLoad{}).flags, kFlagSearch);
  EXPECT_EQ(rig.forces.max_force_element, -1);
  EXPECT_EQ(rig.Step(Uniform(rig.count(), 0.3)).flags, kFlagMove);
  EXPECT_EQ(rig.Step(Uniform(rig.count(), 0.6)).flags, kFlagTouch);
  EXPECT_EQ(rig.element(7).flags, kFlagTouch);
  OpticalLoad load = Uniform(rig.count(), 1.7);
  EXPECT_EQ(rig.Step(load).flags, kFlagTouch);  // just under F_H = 1.8 N
  load.elements[7].normal_n = 1.9;
  EXPECT_EQ(rig.Step(load).flags, kFlagTouch | kFlagOver);
  EXPECT_EQ(rig.element(7).flags, kFlagTouch | kFlagOver);
  EXPECT_EQ(rig.element(6).flags, kFlagTouch);
}

TEST(OpticalThreeAxisEstimator, ReportsTheElementWithTheLargestForceAndItsNormal) {
  Rig rig;
  rig.Baseline();
  for (int k : {0, 3, 12, 30, 40}) {
    OpticalLoad load = Uniform(rig.count(), 0.8);
    load.elements[static_cast<std::size_t>(k)].normal_n = 0.95;
    rig.Step(load);
    EXPECT_EQ(rig.truth.max_force_element, k);
    EXPECT_EQ(rig.forces.max_force_element, k);
    EXPECT_TRUE(rig.forces.repush_direction_S.isApprox(rig.estimator.layout().normal_S(k)));
    EXPECT_NEAR(rig.forces.total_normal_n, 0.8 * 40 + 0.95, 0.02 * 33);
  }
  EXPECT_GT(rig.forces.repush_direction_S.z(), 0);  // into the object
}

TEST(OpticalThreeAxisEstimator, StiffnessClassFromTheForceIncrementAfterTouching) {
  for (double rise_n_per_frame : {0.004, 0.03}) {
    Rig rig;
    rig.Baseline();
    for (int k = 0; k < 15; ++k) {
      rig.Step(Uniform(rig.count(), 0.55 + rise_n_per_frame * k));
      if (k < 10) {
        EXPECT_EQ(rig.forces.stiffness, StiffnessClass::kUnknown) << k;
      }
    }
    // 10 frames at 100 Hz = Δt: ΔF = 0.04 N (soft) or 0.3 N (hard).
    EXPECT_EQ(rig.forces.stiffness,
              rise_n_per_frame < 0.008 ? StiffnessClass::kSoft : StiffnessClass::kHard);
    rig.Step(OpticalLoad{});
    EXPECT_EQ(rig.forces.stiffness, StiffnessClass::kUnknown);
  }
}

TEST(OpticalThreeAxisEstimator, BaselineRemovesUnevenLightingAndFramesPairUp) {
  OpticalSimParams sp;
  sp.background_grey = 5;
  sp.background_ramp_grey = 80;
  Rig rig(sp);
  for (int k = 0; k < 10; ++k) {
    rig.Step(OpticalLoad{});
    EXPECT_FALSE(rig.forces.baseline_ready);
    EXPECT_EQ(rig.forces.flags, kFlagSearch);
  }
  for (int k = 0; k < 10; ++k) {
    rig.Step(OpticalLoad{});
    EXPECT_TRUE(rig.forces.baseline_ready);
    EXPECT_EQ(rig.forces.flags, kFlagSearch);
    for (int i = 0; i < rig.count(); ++i) EXPECT_LT(rig.element(i).force_n.z(), 0.01);
  }
  rig.Step(Uniform(rig.count(), 1.0));
  for (int i = 0; i < rig.count(); ++i) EXPECT_NEAR(rig.element(i).force_n.z(), 1.0, 0.03) << i;
}

TEST(OpticalThreeAxisEstimator, WrongImageSizeChangesNothing) {
  Rig rig;
  GreyImage small;
  small.width = 160;
  small.height = 120;
  OpticalForces out;
  EXPECT_FALSE(rig.estimator.Update(small, 0, out));
  EXPECT_EQ(out.count, 0);
  EXPECT_FALSE(rig.estimator.baseline_ready());
}

// ---- the stage -----------------------------------------------------------------------

TEST(OpticalThreeAxis, BadImageSizesAreCountedAndSkipped) {
  OpticalThreeAxis stage(OpticalThreeAxisParams{});
  testing::StageHarness h(stage, 32);  // images are 75 KiB: keep the rings small
  h.Watch<OpticalForces>("forces");
  GreyImage image;
  image.width = 320;
  image.height = 240;
  h.Feed("images", image, 1);
  image.width = 640;  // more than a GreyImage holds
  image.height = 480;
  h.Feed("images", image, 2);
  image.width = 100;
  image.height = 100;
  h.Feed("images", image, 3);
  image.width = 0;
  h.Feed("images", image, 4);
  image.width = 320;
  image.height = 240;
  h.Feed("images", image, 5);
  h.ProcessAll();
  const auto out = h.Drain<OpticalForces>("forces");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].origin_ns, 1);
  EXPECT_EQ(out[1].origin_ns, 5);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 3u);
}

TEST(OpticalThreeAxis, FollowsTheScriptedSimulatorThroughTheHarness) {
  OpticalSimParams sp;
  OpticalSim sim(sp);
  OpticalThreeAxis stage(OpticalThreeAxisParams{});
  testing::StageHarness hs(sim, 32), he(stage, 32);
  hs.Watch<GreyImage>("images");
  hs.Watch<OpticalTruth>("truth");
  he.Watch<OpticalForces>("forces");
  const int frames = static_cast<int>(std::llround(2.0 / 0.01));  // one script cycle
  int slip_frames = 0, slipping_truth = 0, hold_checked = 0;
  for (int k = 0; k < frames; ++k) {
    hs.SetTimeNs(k * sim.period_ns());
    he.SetTimeNs(k * sim.period_ns());
    hs.Process();
    const auto images = hs.Drain<GreyImage>("images");
    const auto truths = hs.Drain<OpticalTruth>("truth");
    ASSERT_EQ(images.size(), 1u);
    ASSERT_EQ(truths.size(), 1u);
    he.Feed("images", images[0].payload, images[0].origin_ns);
    he.ProcessAll();
    const auto out = he.Drain<OpticalForces>("forces");
    ASSERT_EQ(out.size(), 1u);
    const OpticalForces& f = out[0].payload;
    const OpticalTruth& t = truths[0].payload;
    const bool truth_slips = t.phase == OpticalTruth::Phase::kSlip;
    slipping_truth += truth_slips;
    if ((f.flags & kFlagSlip) != 0) {
      ++slip_frames;
      // Frame 150 opens the release phase, but the spots still moved since frame 149.
      EXPECT_TRUE(truth_slips || k % 200 == 150) << "false slip at frame " << k;
    } else if (truth_slips && k % 200 > 140) {
      ADD_FAILURE() << "missed slip at frame " << k;  // the first slip frame has no history
    }
    if (t.phase == OpticalTruth::Phase::kHold) {
      ++hold_checked;
      EXPECT_EQ(f.max_force_element, t.max_force_element);
      for (int i = 0; i < t.count; ++i) {
        const double truth_n = t.elements[static_cast<std::size_t>(i)].normal_n;
        if (truth_n < 0.1) continue;
        EXPECT_NEAR(f.elements[static_cast<std::size_t>(i)].force_n.z(), truth_n, 0.03 * truth_n)
            << "element " << i << " frame " << k;
      }
    }
  }
  EXPECT_GT(hold_checked, 15);
  EXPECT_GE(slip_frames, slipping_truth - 1);
}

TEST(OpticalThreeAxisEstimator, ResetBaselineCapturesANewOne) {
  OpticalSimParams bright;
  bright.background_grey = 40;  // the lighting changed
  Rig rig;
  rig.Baseline();
  OpticalSimModel relit(bright);
  rig.estimator.ResetBaseline();
  EXPECT_FALSE(rig.estimator.baseline_ready());
  for (int k = 0; k < 10; ++k) {
    relit.Render(OpticalLoad{}, rig.image, rig.truth);
    ASSERT_TRUE(rig.estimator.Update(rig.image, rig.t_ns += kFrameNs, rig.forces));
  }
  ASSERT_TRUE(rig.estimator.baseline_ready());
  relit.Render(Uniform(rig.count(), 1.2), rig.image, rig.truth);
  ASSERT_TRUE(rig.estimator.Update(rig.image, rig.t_ns += kFrameNs, rig.forces));
  for (int i = 0; i < rig.count(); ++i) EXPECT_NEAR(rig.element(i).force_n.z(), 1.2, 0.036) << i;
}

TEST(OpticalForcesSink, CountsFramesAndFlagsAndSkipsMalformedOnes) {
  OpticalForcesSink sink(OpticalForcesSinkParams{});
  testing::StageHarness h(sink, 16);
  OpticalForces f;
  f.count = 41;
  f.flags = kFlagTouch | kFlagSlip;
  f.total_normal_n = 3.5;
  h.Feed("forces", f);
  f.count = 100;  // more elements than a payload holds
  h.Feed("forces", f);
  f.count = 41;
  f.flags = kFlagSearch;
  f.total_normal_n = 0;
  h.Feed("forces", f);
  h.ProcessAll();
  EXPECT_EQ(sink.received(), 2u);
  EXPECT_EQ(sink.touch_frames(), 1u);
  EXPECT_EQ(sink.slip_frames(), 1u);
  EXPECT_EQ(sink.over_frames(), 0u);
  EXPECT_DOUBLE_EQ(sink.peak_total_normal_n(), 3.5);
  EXPECT_EQ(sink.metrics().bad_inputs.Get(), 1u);
}

// ---- the graph file --------------------------------------------------------------------

TEST(OpticalThreeAxisGraph, RunsUnderTheSimulatedClock) {
  std::ifstream file("graphs/optical_three_axis.yaml");
  ASSERT_TRUE(file) << "run from the project root";
  std::stringstream text;
  text << file.rdbuf();
  std::string yaml = text.str();
  const std::size_t at = yaml.find("clock: realtime");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 15, "clock: simulated");
  const auto graph = Graph::FromText(yaml, "optical_three_axis.yaml", BuiltinCatalog(),
                                     {"forces_sink.print_every=0"});
  ASSERT_NE(graph, nullptr);
  Executor executor(*graph, RunOptions{0, 200, false, 32});  // one script cycle
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(20'000'000'000));
  executor.Join();
  ASSERT_FALSE(executor.failure()) << executor.failure()->message;
  const auto* sink = dynamic_cast<const OpticalForcesSink*>(graph->FindStage("forces_sink"));
  ASSERT_NE(sink, nullptr);
  EXPECT_EQ(sink->received(), 200u);
  EXPECT_GT(sink->touch_frames(), 50u);
  EXPECT_GT(sink->slip_frames(), 5u);
  EXPECT_EQ(sink->over_frames(), 0u);  // peak 1.5 N < F_H
  EXPECT_GT(sink->peak_total_normal_n(), 1.5);
}

}  // namespace
}  // namespace vtp
