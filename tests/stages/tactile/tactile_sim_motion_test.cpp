// TactileSim's scripted motions do what their names say, in the truth and in the frames.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stages/sim/tactile_sim_model.h"

namespace vtp {
namespace {

/// Centroid, force and principal axis from noiseless counts (ideal sensor).
struct Blob {
  double force_n = 0, x_m = 0, y_m = 0, angle_rad = 0;
};

Blob BlobOfFrame(const TactileFrame& f, const TactileSimParams& p) {
  Blob b;
  double sx = 0, sy = 0;
  std::vector<double> w(static_cast<std::size_t>(f.size()));
  for (int i = 0; i < f.size(); ++i) {
    w[static_cast<std::size_t>(i)] =
        (f.values[static_cast<std::size_t>(i)] - p.baseline_counts) / p.counts_per_n;
  }
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const double v = w[static_cast<std::size_t>(r * f.cols + c)];
      b.force_n += v;
      sx += v * c * f.pitch_m;
      sy += v * r * f.pitch_m;
    }
  }
  b.x_m = sx / b.force_n;
  b.y_m = sy / b.force_n;
  double mxx = 0, myy = 0, mxy = 0;
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const double v = w[static_cast<std::size_t>(r * f.cols + c)];
      const double dx = c * f.pitch_m - b.x_m, dy = r * f.pitch_m - b.y_m;
      mxx += v * dx * dx;
      myy += v * dy * dy;
      mxy += v * dx * dy;
    }
  }
  b.angle_rad = 0.5 * std::atan2(2 * mxy, mxx - myy);
  return b;
}

TactileSimParams Ideal(const char* motion) {
  TactileSimParams p;
  p.ideal = true;
  p.motion = motion;
  return p;
}

struct Sample {
  ContactTruth truth;
  TactileFrame frame;
};

Sample At(TactileSimModel& model, double t_s) {
  Sample s;
  model.Render(t_s, s.frame, s.truth);
  return s;
}

TEST(TactileSimMotion, PressHoldReleaseRampsHoldsReleasesAndRests) {
  TactileSimParams p = Ideal("press_hold_release");
  p.path_radius_m = 0;
  TactileSimModel model(p);
  EXPECT_NEAR(At(model, 0.25).truth.contacts[0].force_n, 0.5 * p.peak_force_n, 1e-12);  // ramp
  EXPECT_NEAR(At(model, 0.75).truth.contacts[0].force_n, p.peak_force_n, 1e-12);        // hold
  EXPECT_NEAR(At(model, 1.25).truth.contacts[0].force_n, 0.5 * p.peak_force_n, 1e-12);  // release
  EXPECT_EQ(At(model, 1.75).truth.count, 0);                                            // rest
  EXPECT_NEAR(At(model, 2.75).truth.contacts[0].force_n, p.peak_force_n, 1e-12);        // repeats
  const Sample hold = At(model, 0.75);
  EXPECT_FALSE(hold.truth.contacts[0].slipping);  // pressed in place
  EXPECT_NEAR(hold.truth.contacts[0].x_m, 7.5 * p.pitch_m, 1e-12);
  EXPECT_NEAR(BlobOfFrame(hold.frame, p).force_n, p.peak_force_n, 0.005 * p.peak_force_n);
}

TEST(TactileSimMotion, SlideMovesTheCentroidAtTheSetSpeedThenStops) {
  TactileSimParams p = Ideal("slide");
  p.speed_m_s = 0.02;
  p.direction_rad = M_PI / 6;
  p.distance_m = 0.02;  // 1 s of sliding from onset 0.5 s
  p.start_x_m = -0.01;
  TactileSimModel model(p);
  const Sample before = At(model, 0.3), a = At(model, 0.8), b = At(model, 1.2);
  const Sample done = At(model, 1.7), later = At(model, 2.0);
  // Before onset: pressed, still.
  EXPECT_FALSE(before.truth.contacts[0].slipping);
  EXPECT_NEAR(before.truth.contacts[0].x_m, 7.5 * p.pitch_m - 0.01, 1e-12);
  // Sliding: the truth centroid moves at speed along the direction, and slips.
  const double dx = b.truth.contacts[0].x_m - a.truth.contacts[0].x_m;
  const double dy = b.truth.contacts[0].y_m - a.truth.contacts[0].y_m;
  EXPECT_NEAR(std::hypot(dx, dy) / 0.4, p.speed_m_s, 1e-9);
  EXPECT_NEAR(std::atan2(dy, dx), p.direction_rad, 1e-9);
  EXPECT_TRUE(a.truth.contacts[0].slipping);
  EXPECT_NEAR(a.truth.contacts[0].velocity_x_m_s, p.speed_m_s * std::cos(p.direction_rad), 1e-12);
  EXPECT_NEAR(std::hypot(a.truth.contacts[0].shear_x_n, a.truth.contacts[0].shear_y_n),
              p.friction_coefficient * p.peak_force_n, 1e-9);
  // The frames follow it.
  const Blob ba = BlobOfFrame(a.frame, p), bb = BlobOfFrame(b.frame, p);
  EXPECT_NEAR(std::hypot(bb.x_m - ba.x_m, bb.y_m - ba.y_m) / 0.4, p.speed_m_s,
              0.02 * p.pitch_m / 0.4);
  // After distance_m it stops and no longer slips.
  EXPECT_NEAR(std::hypot(done.truth.contacts[0].x_m - before.truth.contacts[0].x_m,
                         done.truth.contacts[0].y_m - before.truth.contacts[0].y_m),
              p.distance_m, 1e-9);
  EXPECT_DOUBLE_EQ(later.truth.contacts[0].x_m, done.truth.contacts[0].x_m);
  EXPECT_FALSE(done.truth.contacts[0].slipping);
}

TEST(TactileSimMotion, RollMovesTheContactWithoutSlip) {
  TactileSimParams p = Ideal("roll");
  p.speed_m_s = 0.01;
  TactileSimModel model(p);
  const Sample a = At(model, 0.7), b = At(model, 1.1);
  EXPECT_NEAR((b.truth.contacts[0].x_m - a.truth.contacts[0].x_m) / 0.4, p.speed_m_s, 1e-9);
  EXPECT_FALSE(a.truth.contacts[0].slipping);
  EXPECT_EQ(a.truth.contacts[0].shear_x_n, 0);
  EXPECT_NEAR(a.truth.contacts[0].velocity_x_m_s, p.speed_m_s, 1e-12);
}

TEST(TactileSimMotion, StickSlipHoldsTheCentroidUntilOnsetThenSlides) {
  TactileSimParams p = Ideal("stick_slip");
  p.onset_s = 0.6;
  p.speed_m_s = 0.01;
  TactileSimModel model(p);
  const double x0 = 7.5 * p.pitch_m, y0 = 7.5 * p.pitch_m;
  double last_shear = -1;
  for (double t = 0.15; t < p.onset_s; t += 0.1) {
    const Sample s = At(model, t);
    ASSERT_EQ(s.truth.count, 1);
    EXPECT_FALSE(s.truth.contacts[0].slipping) << t;
    EXPECT_DOUBLE_EQ(s.truth.contacts[0].x_m, x0);
    EXPECT_DOUBLE_EQ(s.truth.contacts[0].y_m, y0);
    EXPECT_NEAR(BlobOfFrame(s.frame, p).x_m, x0, 1e-3 * p.pitch_m);
    EXPECT_GT(s.truth.contacts[0].shear_x_n, last_shear);  // tangential load builds
    last_shear = s.truth.contacts[0].shear_x_n;
  }
  EXPECT_NEAR(At(model, p.onset_s - 1e-6).truth.contacts[0].shear_x_n,
              p.friction_coefficient * p.peak_force_n, 1e-5);
  EXPECT_FALSE(At(model, p.onset_s - 1e-6).truth.contacts[0].slipping);
  EXPECT_TRUE(At(model, p.onset_s).truth.contacts[0].slipping);
  const Sample after = At(model, p.onset_s + 0.5);
  EXPECT_TRUE(after.truth.contacts[0].slipping);
  EXPECT_NEAR(after.truth.contacts[0].x_m - x0, 0.5 * p.speed_m_s, 1e-12);
  EXPECT_NEAR(BlobOfFrame(after.frame, p).x_m - x0, 0.5 * p.speed_m_s, 0.01 * p.pitch_m);
}

TEST(TactileSimMotion, RotateTurnsTheLineAtTheAngularSpeed) {
  TactileSimParams p = Ideal("rotate");
  p.indenter = "line";
  p.line_length_m = 0.04;
  p.line_half_width_m = 0.005;
  p.orientation_rad = 0.1;
  p.angular_speed_rad_s = 0.5;
  TactileSimModel model(p);
  EXPECT_NEAR(At(model, 0.3).truth.contacts[0].orientation_rad, 0.1, 1e-12);  // before onset
  EXPECT_FALSE(At(model, 0.3).truth.contacts[0].slipping);
  for (double t : {0.7, 1.3, 2.1, 3.4}) {
    const Sample s = At(model, t);
    const double expected = std::remainder(0.1 + 0.5 * (t - p.onset_s), M_PI);
    EXPECT_NEAR(s.truth.contacts[0].orientation_rad, expected, 1e-12) << t;
    EXPECT_TRUE(s.truth.contacts[0].slipping);
    EXPECT_LT(std::abs(std::remainder(BlobOfFrame(s.frame, p).angle_rad - expected, M_PI)),
              M_PI / 180)
        << t;
  }
}

TEST(TactileSimMotion, LoadStepsStepTheForceAtKnownTimes) {
  TactileSimParams p = Ideal("load_steps");
  p.onset_s = 0.2;
  p.step_period_s = 0.3;
  p.step_count = 4;
  p.peak_force_n = 4;
  TactileSimModel model(p);
  EXPECT_EQ(At(model, 0.19).truth.count, 0);
  const double expected[][2] = {{0.2, 1}, {0.49, 1}, {0.5, 2}, {0.79, 2},
                                {0.8, 3}, {1.1, 4},  {1.5, 4}, {9.0, 4}};
  for (const auto& [t, force] : expected) {
    const Sample s = At(model, t);
    ASSERT_EQ(s.truth.count, 1) << t;
    EXPECT_DOUBLE_EQ(s.truth.contacts[0].force_n, force) << t;
    EXPECT_NEAR(BlobOfFrame(s.frame, p).force_n, force, 0.005 * force) << t;
  }
}

TEST(TactileSimMotion, NoneLeavesTheArrayUnloaded) {
  TactileSimModel model(Ideal("none"));
  const Sample s = At(model, 1.0);
  EXPECT_EQ(s.truth.count, 0);
  for (int i = 0; i < s.frame.size(); ++i)
    EXPECT_EQ(s.frame.values[static_cast<std::size_t>(i)], 100);
}

TEST(TactileSimMotion, FurtherIndentersRideAlongAtTheirOffsets) {
  TactileSimParams p = Ideal("rotate");
  p.indenter = "sphere";
  p.contact_radius_m = 0.006;
  p.extra[0] = {"punch", 0.02, 0.0, 0.5};
  p.extra[1] = {"sphere", -0.015, 0.01, 1.0};
  p.angular_speed_rad_s = 1.0;
  TactileSimModel model(p);
  const Sample s = At(model, 0.5 + M_PI / 4);  // turned by 45°
  ASSERT_EQ(s.truth.count, 3);
  const ContactTruth::Contact& c0 = s.truth.contacts[0];
  const ContactTruth::Contact& c1 = s.truth.contacts[1];
  const ContactTruth::Contact& c2 = s.truth.contacts[2];
  EXPECT_EQ(c1.id, 1);
  EXPECT_EQ(c2.id, 2);
  EXPECT_NEAR(c1.x_m - c0.x_m, 0.02 * std::cos(M_PI / 4), 1e-12);
  EXPECT_NEAR(c1.y_m - c0.y_m, 0.02 * std::sin(M_PI / 4), 1e-12);
  EXPECT_NEAR(c1.force_n, 0.5 * p.peak_force_n, 1e-12);
  EXPECT_NEAR(c1.area_m2, M_PI * p.punch_radius_m * p.punch_radius_m, 1e-15);
  // A point of a rotating rigid object moves at ω × offset.
  EXPECT_NEAR(c1.velocity_x_m_s, -p.angular_speed_rad_s * (c1.y_m - c0.y_m), 1e-12);
  EXPECT_NEAR(c2.force_n, p.peak_force_n, 1e-12);
  // The frame holds all three.
  EXPECT_NEAR(BlobOfFrame(s.frame, p).force_n, 2.5 * p.peak_force_n, 0.005 * 2.5 * p.peak_force_n);
}

}  // namespace
}  // namespace vtp
