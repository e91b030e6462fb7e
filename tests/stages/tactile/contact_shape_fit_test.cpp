// The Hertz-ellipse fit behind ContactFeatures' `fit_orientation`: its taxel integrals
// against brute force, recovery of a rendered ellipse, the ambiguity of a contact narrower
// than a taxel, and bad input.

#include "stages/tactile/contact_shape_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "stages/tactile/axis_angle.h"

namespace vtp {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr int kRows = 10, kCols = 11;

/// Mean pressure of `e` over taxel (row, col) by an n × n midpoint rule.
double BruteForce(const HertzEllipse& e, int row, int col, int n) {
  const double c = std::cos(e.angle_rad), s = std::sin(e.angle_rad);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double dx = col - 0.5 + (j + 0.5) / n - e.x, dy = row - 0.5 + (i + 0.5) / n - e.y;
      const double u = (dx * c + dy * s) / e.a, v = (-dx * s + dy * c) / e.b;
      if (u * u + v * v < 1) sum += e.peak_pa * std::sqrt(1 - u * u - v * v);
    }
  }
  return sum / (n * n);
}

struct Rendered {
  std::vector<float> values;
  std::vector<std::uint8_t> use;
  TaxelGrid Grid() const { return {kRows, kCols, 1.0, values}; }
  ShapeFitWindow Window() const { return {0, 0, kRows, kCols, Grid(), use}; }
};

Rendered Render(const HertzEllipse& e) {
  std::vector<double> m(kRows * kCols);
  RenderHertzEllipse(e, 0, 0, kRows, kCols, m);
  return {std::vector<float>(m.begin(), m.end()), std::vector<std::uint8_t>(m.size(), 1)};
}

TEST(ContactShapeFit, TaxelIntegralsMatchBruteForce) {
  for (const double angle : {0.0, 0.2, 0.7, 1.0, -1.4}) {
    const HertzEllipse e{5.3, 4.2, angle, 2.0, 0.4, 1000};
    std::vector<double> m(kRows * kCols);
    RenderHertzEllipse(e, 0, 0, kRows, kCols, m);
    double total = 0, worst = 0;
    for (int r = 0; r < kRows; ++r) {
      for (int c = 0; c < kCols; ++c) {
        const double b = BruteForce(e, r, c, 200);
        total += m[static_cast<std::size_t>(r * kCols + c)];
        worst = std::max(worst, std::fabs(b - m[static_cast<std::size_t>(r * kCols + c)]));
      }
    }
    // 6 midpoint lines per taxel along one axis: within 0.3 % of the peak per taxel.
    EXPECT_LT(worst, 3) << angle;
    EXPECT_NEAR(total, 2.0 / 3 * std::numbers::pi * 2.0 * 0.4 * 1000, 2) << angle;
  }
}

TEST(ContactShapeFit, RecoversARenderedEllipse) {
  // A contact 1.8 taxels wide over three rows: its angle is fixed by the data, and found
  // from a start 5° and a tenth of a taxel off. (Over two rows only, even this width
  // could trade angle for width: see the next test.)
  for (const double angle : {0.0, 0.1, 0.5, 0.8, 1.2, -0.6}) {
    const HertzEllipse truth{5.3, 4.2, angle, 2.5, 0.9, 1000};
    const Rendered r = Render(truth);
    HertzEllipse start = truth;
    start.x += 0.1, start.y -= 0.08, start.angle_rad += 5 * kDeg, start.a *= 1.2;
    start.b = 0.6, start.peak_pa *= 0.8;
    const HertzFitResult fit = FitHertzEllipse(r.Window(), start);
    ASSERT_TRUE(fit.ok) << angle;
    EXPECT_LT(AxisDistance(fit.ellipse.angle_rad, angle), 1e-4) << angle;
    EXPECT_NEAR(fit.ellipse.x, truth.x, 1e-4) << angle;
    EXPECT_NEAR(fit.ellipse.y, truth.y, 1e-4) << angle;
    EXPECT_NEAR(fit.ellipse.a, truth.a, 1e-3) << angle;
    EXPECT_NEAR(fit.ellipse.b, truth.b, 1e-3) << angle;
    EXPECT_LT(fit.rms_pa, 1e-3 * fit.rms_start_pa) << angle;
    EXPECT_TRUE(std::isfinite(fit.angle_rad_per_pa)) << angle;
  }
}

TEST(ContactShapeFit, ANarrowContactTradesItsAngleForItsWidth) {
  // 0.8 taxels wide and 11.5° off the rows, over two rows: an ellipse 2° further round and
  // 16 % wider gives the same taxels to within 1e-4 of their largest value, far below any
  // sensor's noise. No estimator can tell them apart; the fit, started at either, stays.
  const HertzEllipse truth{5.3, 4.2, 0.2, 2.0, 0.4, 1000};
  const Rendered r = Render(truth);
  HertzEllipse other = truth;
  other.angle_rad = truth.angle_rad + 2 * kDeg;
  other.b = 0.45;
  HertzFitOptions fixed;
  fixed.fix_angle = true;
  const HertzFitResult fit = FitHertzEllipse(r.Window(), other, fixed);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.ellipse.angle_rad, truth.angle_rad + 2 * kDeg, 1e-12);
  float peak = 0;
  for (const float v : r.values) peak = std::max(peak, v);
  EXPECT_LT(fit.rms_pa, 1e-4 * peak) << fit.rms_pa;
  EXPECT_GT(fit.ellipse.b, 0.42);
}

TEST(ContactShapeFit, BadInputIsNotFitted) {
  const HertzEllipse truth{5.3, 4.6, 0.3, 2.5, 0.8, 1000};
  Rendered r = Render(truth);
  // A window over kMaxWindowTaxels.
  std::vector<float> big(kMaxWindowTaxels + 1, 1.0f);
  std::vector<std::uint8_t> all(big.size(), 1);
  const TaxelGrid row{1, kMaxWindowTaxels + 1, 1.0, big};
  EXPECT_FALSE(FitHertzEllipse({0, 0, 1, kMaxWindowTaxels + 1, row, all}, truth).ok);
  // Too few usable taxels, or a window reaching outside the grid.
  std::vector<std::uint8_t> none(r.use.size(), 0);
  EXPECT_FALSE(FitHertzEllipse({0, 0, kRows, kCols, r.Grid(), none}, truth).ok);
  EXPECT_FALSE(FitHertzEllipse({0, 0, kRows + 1, kCols, r.Grid(), r.use}, truth).ok);
  EXPECT_FALSE(FitHertzEllipse({1, 0, kRows, kCols, r.Grid(), r.use}, truth).ok);
  // A start that is not finite or not an ellipse.
  HertzEllipse bad = truth;
  bad.angle_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(FitHertzEllipse(r.Window(), bad).ok);
  bad = truth;
  bad.b = 0;
  EXPECT_FALSE(FitHertzEllipse(r.Window(), bad).ok);
  // NaN taxels are left out, not propagated.
  r.values[3] = std::numeric_limits<float>::quiet_NaN();
  const HertzFitResult fit = FitHertzEllipse(r.Window(), truth);
  EXPECT_TRUE(fit.ok);
  EXPECT_LT(AxisDistance(fit.ellipse.angle_rad, truth.angle_rad), 1e-4);
}

TEST(ContactShapeFit, StartFromMomentsOfARenderedEllipse) {
  const HertzEllipse truth{5.3, 4.6, 0.4, 2.5, 0.8, 1000};
  const Rendered r = Render(truth);
  ContactSegment seg;
  for (int i = 0; i < kRows * kCols; ++i) {
    const double v = r.values[static_cast<std::size_t>(i)];
    seg.sum_pa += v, seg.x += v * (i % kCols), seg.y += v * (i / kCols);
  }
  seg.x /= seg.sum_pa, seg.y /= seg.sum_pa;
  for (int i = 0; i < kRows * kCols; ++i) {
    const double v = r.values[static_cast<std::size_t>(i)];
    const double dx = i % kCols - seg.x, dy = i / kCols - seg.y;
    seg.mu20 += v * dx * dx / seg.sum_pa, seg.mu11 += v * dx * dy / seg.sum_pa;
    seg.mu02 += v * dy * dy / seg.sum_pa;
  }
  const HertzEllipse start = HertzStartFromMoments(seg);
  EXPECT_NEAR(start.a, truth.a, 0.1);
  EXPECT_NEAR(start.b, truth.b, 0.1);
  EXPECT_NEAR(start.peak_pa, truth.peak_pa, 100);
  const HertzFitResult fit = FitHertzEllipse(r.Window(), start);
  ASSERT_TRUE(fit.ok);
  EXPECT_LT(AxisDistance(fit.ellipse.angle_rad, truth.angle_rad), 1e-4);
}

}  // namespace
}  // namespace vtp
