// The indenters' pressure distributions: taxel integration against the exact truth.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stages/sim/tactile_contact_model.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/axis_angle.h"

namespace vtp {
namespace {

/// Centroid, total and principal-axis angle of a taxel force map (taxel-centre moments).
struct Blob {
  double force_n = 0, x_m = 0, y_m = 0, angle_rad = 0;
};

Blob BlobOf(std::span<const double> f, const TaxelGeometry& g) {
  Blob b;
  double sx = 0, sy = 0;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const double w = f[static_cast<std::size_t>(r * g.cols + c)];
      b.force_n += w;
      sx += w * c * g.pitch_m;
      sy += w * r * g.pitch_m;
    }
  }
  b.x_m = sx / b.force_n;
  b.y_m = sy / b.force_n;
  double mxx = 0, myy = 0, mxy = 0;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const double w = f[static_cast<std::size_t>(r * g.cols + c)];
      const double dx = c * g.pitch_m - b.x_m, dy = r * g.pitch_m - b.y_m;
      mxx += w * dx * dx;
      myy += w * dy * dy;
      mxy += w * dx * dy;
    }
  }
  b.angle_rad = 0.5 * std::atan2(2 * mxy, mxx - myy);
  return b;
}

TaxelGeometry Grid(int rows = 16, int cols = 16, double pitch_m = 0.005) {
  return {rows, cols, pitch_m, 0, 8};
}

/// Brute-force midpoint integral of a patch over a rectangle, for reference.
PatchMoments BruteForce(const PressurePatch& p, double x0, double x1, double y0, double y1, int n) {
  PatchMoments m;
  const double hx = (x1 - x0) / n, hy = (y1 - y0) / n;
  for (int i = 0; i < n; ++i) {
    const double x = x0 + (i + 0.5) * hx;
    for (int j = 0; j < n; ++j) {
      const double y = y0 + (j + 0.5) * hy;
      const double q = p.PressurePa(x, y) * hx * hy;
      m.force_n += q;
      m.first_moment_x_n_m += q * x;
      m.first_moment_y_n_m += q * y;
      m.area_m2 += q > 0 ? hx * hy : 0;
    }
  }
  return m;
}

TEST(PressurePatch, WholePatchIntegratesToItsForce) {
  const double a = 0.004;
  for (const PressurePatch& p :
       {MakeSpherePatch(2.0, a), MakePunchPatch(2.0, a), MakeLinePatch(2.0, a / 4, 0.02, 0.3)}) {
    const PatchMoments brute = BruteForce(p, -0.012, 0.012, -0.012, 0.012, 1200);
    EXPECT_NEAR(brute.force_n, 2.0, 2e-3) << static_cast<int>(p.shape);
    EXPECT_NEAR(brute.area_m2, p.AreaM2(), 2e-3 * p.AreaM2());
    const PatchMoments exact = IntegrateOverRect(p, -1, 1, -1, 1);
    EXPECT_DOUBLE_EQ(exact.force_n, 2.0);
    EXPECT_DOUBLE_EQ(exact.area_m2, p.AreaM2());
  }
}

TEST(PressurePatch, HalfASphereHasItsCentroidAtThreeEighthsOfTheRadius) {
  // The Hertz marginal along x is ∝ (a² − x²), so the half x > 0 has x̄ = 3a/8.
  const double a = 0.006;
  const PatchMoments m = IntegrateOverRect(MakeSpherePatch(3.0, a), 0, 1, -1, 1);
  EXPECT_NEAR(m.force_n, 1.5, 1.5e-9);
  EXPECT_NEAR(m.first_moment_x_n_m / m.force_n, 3 * a / 8, 1e-9 * a);
  EXPECT_NEAR(m.first_moment_y_n_m / m.force_n, 0, 1e-9 * a);
  EXPECT_NEAR(m.area_m2, M_PI * a * a / 2, 1e-9 * a * a);
}

TEST(PressurePatch, HalfAPunchHasTheHalfDiscCentroid) {
  const double a = 0.005;
  const PatchMoments m = IntegrateOverRect(MakePunchPatch(1.0, a), -1, 1, -1, 0);
  EXPECT_NEAR(m.force_n, 0.5, 1e-9);
  EXPECT_NEAR(m.first_moment_y_n_m / m.force_n, -4 * a / (3 * M_PI), 1e-9 * a);
}

TEST(PressurePatch, ClippedIntegralsMatchBruteForce) {
  // Rectangles cutting each patch in different ways, including off-centre corners.
  const double rects[][4] = {{-0.001, 0.02, -0.02, 0.02},
                             {-0.02, 0.0025, -0.003, 0.02},
                             {0.001, 0.006, 0.0005, 0.004},
                             {-0.004, 0.003, -0.0035, 0.002}};
  for (const PressurePatch& p :
       {MakeSpherePatch(2.0, 0.005), MakePunchPatch(2.0, 0.004),
        MakeLinePatch(2.0, 0.0015, 0.02, 0.6), MakeLinePatch(2.0, 0.0015, 0.02, -1.2)}) {
    for (const auto& r : rects) {
      const PatchMoments exact = IntegrateOverRect(p, r[0], r[1], r[2], r[3]);
      const PatchMoments brute = BruteForce(p, r[0], r[1], r[2], r[3], 1000);
      ASSERT_GT(brute.force_n, 0.001);
      EXPECT_NEAR(exact.force_n, brute.force_n, 2e-3 * brute.force_n);
      EXPECT_NEAR(exact.first_moment_x_n_m / exact.force_n,
                  brute.first_moment_x_n_m / brute.force_n, 2e-6);
      EXPECT_NEAR(exact.first_moment_y_n_m / exact.force_n,
                  brute.first_moment_y_n_m / brute.force_n, 2e-6);
      EXPECT_NEAR(exact.area_m2, brute.area_m2, 3e-3 * brute.area_m2 + 1e-9);
    }
  }
}

TEST(TaxelIntegration, SphereCentroidWithinOneHundredthOfAPitchAndForceWithinHalfAPercent) {
  // Contacts 3.2 to 6 taxels across, at sub-taxel offsets over a whole pitch.
  const TaxelGeometry g = Grid();
  std::vector<double> f(256);
  for (double a_pitch : {1.6, 2.0, 2.4, 3.0}) {
    const PressurePatch patch = MakeSpherePatch(2.0, a_pitch * g.pitch_m);
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double x = (7.5 + i / 7.0) * g.pitch_m, y = (7.0 + j / 7.0) * g.pitch_m;
        std::fill(f.begin(), f.end(), 0.0);
        AddTaxelForces(patch, x, y, g, f);
        const Blob b = BlobOf(f, g);
        EXPECT_NEAR(b.x_m, x, 0.01 * g.pitch_m) << a_pitch << " " << i << " " << j;
        EXPECT_NEAR(b.y_m, y, 0.01 * g.pitch_m) << a_pitch << " " << i << " " << j;
        EXPECT_NEAR(b.force_n, 2.0, 0.005 * 2.0);
      }
    }
  }
}

TEST(TaxelIntegration, EachTaxelHoldsThePressureIntegratedOverItsSquare) {
  // Against brute force (200 × 200 points per taxel), for every indenter, including a
  // line steep enough to be integrated exactly along x instead of y. The error sits in
  // taxels the contact's rim crosses and falls as 1/n²: at most 0.05 % of the contact's
  // force at the default 8 lines, 0.01 % at 16. The punch is exact.
  for (const auto& [subsamples, tolerance] : {std::pair{8, 6e-4}, {16, 1.5e-4}}) {
    TaxelGeometry g = Grid(8, 8);
    g.subsamples = subsamples;
    std::vector<double> f(64);
    for (const PressurePatch& p :
         {MakeSpherePatch(2.0, 0.007), MakePunchPatch(2.0, 0.006),
          MakeLinePatch(2.0, 0.002, 0.025, 0.4), MakeLinePatch(2.0, 0.002, 0.025, 1.3)}) {
      std::fill(f.begin(), f.end(), 0.0);
      const double x = 3.3 * g.pitch_m, y = 3.6 * g.pitch_m;
      AddTaxelForces(p, x, y, g, f);
      for (int r = 0; r < g.rows; ++r) {
        for (int c = 0; c < g.cols; ++c) {
          const double x0 = (c - 0.5) * g.pitch_m - x, y0 = (r - 0.5) * g.pitch_m - y;
          const PatchMoments brute = BruteForce(p, x0, x0 + g.pitch_m, y0, y0 + g.pitch_m, 200);
          EXPECT_NEAR(f[static_cast<std::size_t>(r * g.cols + c)], brute.force_n,
                      tolerance * p.force_n)
              << static_cast<int>(p.shape) << " taxel " << r << "," << c << " n " << subsamples;
        }
      }
    }
  }
}

TEST(TaxelIntegration, LineOrientationFromSecondMomentsWithinOneDegree) {
  // Taxel-centre second moments alias a contact narrower than a taxel: a 30 mm line
  // 4 mm wide reads up to 5° off near the grid axes, 10 mm wide 1.2°, and a 40 mm one
  // 10 mm wide (this one) 0.8° at worst. The integration itself matches brute force.
  const TaxelGeometry g = Grid();
  std::vector<double> f(256);
  for (double deg : {0.0, 5.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 90.0, -20.0, -45.0, -80.0}) {
    const double theta = deg * M_PI / 180;
    const PressurePatch patch = MakeLinePatch(2.0, 0.005, 0.04, theta);
    for (double shift : {0.0, 0.3, 0.7}) {
      const double x = (7.5 + shift) * g.pitch_m, y = (7.2 + shift / 2) * g.pitch_m;
      std::fill(f.begin(), f.end(), 0.0);
      AddTaxelForces(patch, x, y, g, f);
      const Blob b = BlobOf(f, g);
      EXPECT_LT(AxisDistance(b.angle_rad, theta), M_PI / 180) << deg << " " << shift;
      EXPECT_NEAR(b.force_n, 2.0, 0.005 * 2.0) << deg;
    }
  }
}

TEST(TaxelIntegration, OffTheEdgeTheTaxelsHoldExactlyWhatTheTruthSays) {
  // A sphere hanging over the corner of the array: the truth is the part on the sensor.
  TaxelGeometry g = Grid();
  g.subsamples = 32;
  std::vector<double> f(256);
  const PressurePatch patch = MakeSpherePatch(2.0, 0.008);
  const double x = -0.001, y = 15.2 * g.pitch_m;
  AddTaxelForces(patch, x, y, g, f);
  const PatchMoments on = IntegrateOnSensor(patch, x, y, g);
  const Blob b = BlobOf(f, g);
  ASSERT_LT(on.force_n, 1.0);
  EXPECT_GT(on.force_n, 0.3);
  EXPECT_NEAR(b.force_n, on.force_n, 0.002 * on.force_n);
  // The truth centroid is inside the sensor, pulled in from the indenter's centre.
  const double truth_x = x + on.first_moment_x_n_m / on.force_n;
  const double truth_y = y + on.first_moment_y_n_m / on.force_n;
  EXPECT_GT(truth_x, x + 0.002);
  EXPECT_LT(truth_y, y - 0.001);
  // Taxel-centre moments are biased at the edge (half the mass sits in border taxels);
  // they still agree with the truth to a fraction of a pitch.
  EXPECT_NEAR(b.x_m, truth_x, 0.1 * g.pitch_m);
  EXPECT_NEAR(b.y_m, truth_y, 0.1 * g.pitch_m);
}

TEST(TactileSimModel, NoiselessCountsGiveTruthCentroidAndForce) {
  // The whole chain, non-idealities off: counts → force → centroid against the truth.
  TactileSimParams p;
  p.ideal = true;
  p.motion = "slide";
  p.start_x_m = -0.004;
  p.start_y_m = 0.0013;
  p.direction_rad = 0.4;
  p.speed_m_s = 0.01;
  p.distance_m = 0.01;
  TactileSimModel model(p);
  TactileFrame frame;
  ContactTruth truth;
  std::vector<double> force(256);
  for (double t = 0.2; t < 1.6; t += 0.07) {
    model.Render(t, frame, truth);
    ASSERT_EQ(truth.count, 1);
    for (int i = 0; i < frame.size(); ++i) {
      force[static_cast<std::size_t>(i)] =
          (frame.values[static_cast<std::size_t>(i)] - p.baseline_counts) / p.counts_per_n;
    }
    const Blob b = BlobOf(force, model.geometry());
    EXPECT_NEAR(b.x_m, truth.contacts[0].x_m, 0.01 * p.pitch_m) << t;
    EXPECT_NEAR(b.y_m, truth.contacts[0].y_m, 0.01 * p.pitch_m) << t;
    EXPECT_NEAR(b.force_n, truth.contacts[0].force_n, 0.005 * truth.contacts[0].force_n);
  }
}

TEST(TactileSimModel, TaxelForcesSumToTheTruthForceForEveryIndenter) {
  for (const char* indenter : {"sphere", "line", "punch"}) {
    TactileSimParams p;
    p.ideal = true;
    p.indenter = indenter;
    p.motion = "rotate";
    p.start_x_m = 0.031;  // partly off the right edge part of the time
    TactileSimModel model(p);
    TactileFrame frame;
    ContactTruth truth;
    for (double t = 0.3; t < 3; t += 0.25) {
      model.Render(t, frame, truth);
      ASSERT_EQ(truth.count, 1) << indenter;
      double sum = 0, counts = 0;
      for (int i = 0; i < frame.size(); ++i) {
        sum += model.TaxelForces()[static_cast<std::size_t>(i)];
        counts += frame.values[static_cast<std::size_t>(i)] - p.baseline_counts;
      }
      EXPECT_LT(truth.contacts[0].force_n, p.peak_force_n * (1 + 1e-12));
      EXPECT_NEAR(sum, truth.contacts[0].force_n, 0.005 * truth.contacts[0].force_n)
          << indenter << " t " << t;
      EXPECT_NEAR(counts / p.counts_per_n, sum, 0.001 * sum) << indenter;
    }
  }
}

TEST(TactileSimModel, ContactAreaAndOrientationTruth) {
  TactileSimParams p;
  p.ideal = true;
  p.motion = "slide";
  p.speed_m_s = 0;
  p.indenter = "line";
  p.orientation_rad = 2.0;  // folded into (−π/2, π/2]
  TactileSimModel model(p);
  TactileFrame frame;
  ContactTruth truth;
  model.Render(1.0, frame, truth);
  ASSERT_EQ(truth.count, 1);
  EXPECT_NEAR(truth.contacts[0].orientation_rad, 2.0 - M_PI, 1e-12);
  EXPECT_NEAR(truth.contacts[0].area_m2, M_PI * p.line_length_m / 2 * p.line_half_width_m, 1e-12);
  EXPECT_NEAR(truth.contacts[0].force_n, p.peak_force_n, 1e-12);
}

}  // namespace
}  // namespace vtp
