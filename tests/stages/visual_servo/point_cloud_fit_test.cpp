#include "stages/visual_servo/point_cloud_fit.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/stages/visual_servo/kinematic_sim.h"

namespace vtp {
namespace {

using testing::MakePose;
constexpr double kPi = std::numbers::pi;

TEST(PointCloudFit, RegistrationMatchesHandComputedTransform) {
  // Object: 90° about z, at (1, 2, 0). Sensor: 180° about x, at (1, 2, 0.5).
  const Eigen::Isometry3d X_WO =
      MakePose({1, 2, 0}, Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Isometry3d X_WS =
      MakePose({1, 2, 0.5}, Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
  // p_c^s = (0.01, 0.02, 0): R_WS maps it to (0.01, −0.02, 0), so p^w = (1.01, 1.98, 0.5);
  // X_OW = R_z(−90°)·(p − (1, 2, 0)) = R_z(−90°)·(0.01, −0.02, 0.5) = (−0.02, −0.01, 0.5).
  const Eigen::Vector3d p_O = RegisterContact(X_WO, X_WS, {0.01, 0.02, 0});
  EXPECT_NEAR(p_O.x(), -0.02, 1e-12);
  EXPECT_NEAR(p_O.y(), -0.01, 1e-12);
  EXPECT_NEAR(p_O.z(), 0.5, 1e-12);
}

TEST(PointCloudFit, CloudKeepsMinimumSpacingAndCapacity) {
  ContactCloud cloud(0.001, 3);
  EXPECT_EQ(cloud.Add({0, 0, 0}), ContactCloud::AddResult::kAdded);
  EXPECT_EQ(cloud.Add({0.0005, 0, 0}), ContactCloud::AddResult::kTooClose);
  EXPECT_EQ(cloud.Add({0, 0, 0}), ContactCloud::AddResult::kTooClose);  // a resting contact
  EXPECT_EQ(cloud.Add({0.0011, 0, 0}), ContactCloud::AddResult::kAdded);
  EXPECT_EQ(cloud.Add({0, 0.002, 0}), ContactCloud::AddResult::kAdded);
  EXPECT_EQ(cloud.Add({0.01, 0.01, 0}), ContactCloud::AddResult::kFull);
  EXPECT_EQ(cloud.Add({NAN, 0, 0}), ContactCloud::AddResult::kNotFinite);
  EXPECT_EQ(cloud.size(), 3);
}

TEST(PointCloudFit, PlaneFitRecoversNoisyPlane) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 0.9).normalized();
  const double d = 0.05;
  const Eigen::Vector3d e1 = n.unitOrthogonal();
  const Eigen::Vector3d e2 = n.cross(e1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  std::normal_distribution<double> noise(0, 0.0002);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 500; ++i)
    points.push_back(d * n + u(rng) * e1 + u(rng) * e2 + noise(rng) * n);
  const PlaneFit f = FitPlane(points);
  ASSERT_TRUE(f.ok);
  EXPECT_GT(std::abs(f.normal.dot(n)), 1 - 1e-5);
  EXPECT_NEAR(f.offset_m * f.normal.dot(n), d, 5e-5);
  EXPECT_NEAR(f.rms_m, 0.0002, 0.00003);
}

TEST(PointCloudFit, PlaneFitRefusesDegenerateInput) {
  EXPECT_FALSE(FitPlane(std::vector<Eigen::Vector3d>{{0, 0, 0}, {1, 0, 0}}).ok);
  EXPECT_FALSE(FitPlane(std::vector<Eigen::Vector3d>{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}).ok);
  EXPECT_FALSE(FitCylinder(std::vector<Eigen::Vector3d>{{0, 0, 0}, {1, 0, 0}}).ok);
}

struct CylinderCase {
  double arc_rad;                  // angular extent of the explored patch
  double length_m;                 // along the axis
  double max_radius_error = 0.03;  ///< bound on |r̂ − r| / r
};

/// Points on a known cylinder (radius 20 mm, an oblique axis), with radial noise.
std::vector<Eigen::Vector3d> CylinderPoints(const Eigen::Isometry3d& X_OC, double radius_m,
                                            const CylinderCase& c, double noise_m, int n,
                                            unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-c.arc_rad / 2, c.arc_rad / 2);
  std::uniform_real_distribution<double> along(-c.length_m / 2, c.length_m / 2);
  std::normal_distribution<double> noise(0, noise_m);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const double a = angle(rng);
    const double r = radius_m + noise(rng);
    points.push_back(X_OC * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), along(rng)));
  }
  return points;
}

TEST(PointCloudFit, CylinderFitOnNoisyContactsMeetsTheIssueBar) {
  const double radius = 0.020;
  const Eigen::Isometry3d X_OC = MakePose(
      {0.01, -0.02, 0.03}, Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, -1, 0.5).normalized()));
  // Patches of an S-shaped palpation: short and wide, long and narrow, and a full ring.
  // The issue's bar is 3 %; each case holds 2x its published error (docs/fusion.md:
  // +0.26, +0.15, +0.58, +0.03 %).
  for (const CylinderCase c :
       {CylinderCase{kPi / 2, 0.06, 0.0052}, CylinderCase{2 * kPi / 3, 0.01, 0.003},
        CylinderCase{kPi / 3, 0.04, 0.0116}, CylinderCase{2 * kPi, 0.004, 0.0006}}) {
    const std::vector<Eigen::Vector3d> points = CylinderPoints(X_OC, radius, c, 0.0002, 800, 11);
    const CylinderFit f = FitCylinder(points);
    ASSERT_TRUE(f.ok) << "arc " << c.arc_rad;
    EXPECT_LT(std::abs(f.radius_m - radius) / radius, c.max_radius_error)
        << "arc " << c.arc_rad << " r " << f.radius_m;
    EXPECT_LE(f.rms_m, 0.0005);
    EXPECT_NEAR(f.rms_m, 0.0002, 0.00005);
    const Eigen::Vector3d axis = X_OC.linear().col(2);
    EXPECT_GT(std::abs(f.axis_direction.dot(axis)), std::cos(2.0 * kPi / 180))
        << "arc " << c.arc_rad;
    // The fitted axis passes through the true one.
    const Eigen::Vector3d q = f.axis_point_m - X_OC.translation();
    EXPECT_LT((q - q.dot(axis) * axis).norm(), 0.001);
    RecordProperty(
        "radius_error_percent_arc" + std::to_string(static_cast<int>(c.arc_rad * 180 / kPi)),
        std::to_string(100 * (f.radius_m - radius) / radius));
    std::printf(
        "arc %3.0f deg, length %4.1f mm: radius %.4f mm (%.2f %%), rms %.4f mm, %d iterations\n",
        c.arc_rad * 180 / kPi, c.length_m * 1e3, f.radius_m * 1e3,
        100 * (f.radius_m - radius) / radius, f.rms_m * 1e3, f.iterations);
  }
}

// radius_sigma_m is the radius's spread over noise draws: within 25 % of the standard
// deviation of 200 fits of independent draws, for a narrow arc (poorly determined) and a
// wide one; and the narrow arc's is the larger by far.
TEST(PointCloudFit, RadiusSigmaIsTheSpreadOfTheFittedRadius) {
  const Eigen::Isometry3d X_OC =
      MakePose({0, 0.01, 0}, Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  double sigma_of[2] = {0, 0};
  int k = 0;
  for (const CylinderCase c : {CylinderCase{kPi / 3, 0.02}, CylinderCase{kPi, 0.02}}) {
    double sum = 0, sum2 = 0, sigma_sum = 0;
    const int trials = 200;
    for (int t = 0; t < trials; ++t) {
      const CylinderFit f =
          FitCylinder(CylinderPoints(X_OC, 0.02, c, 0.0002, 300, static_cast<unsigned>(100 + t)));
      ASSERT_TRUE(f.ok);
      sum += f.radius_m;
      sum2 += f.radius_m * f.radius_m;
      sigma_sum += f.radius_sigma_m;
    }
    const double mean = sum / trials;
    const double spread = std::sqrt(std::max(sum2 / trials - mean * mean, 0.0));
    const double sigma = sigma_sum / trials;
    std::printf("arc %3.0f deg: radius spread %.4f mm, mean radius_sigma %.4f mm\n",
                c.arc_rad * 180 / kPi, spread * 1e3, sigma * 1e3);
    EXPECT_NEAR(sigma, spread, 0.25 * spread) << "arc " << c.arc_rad;
    sigma_of[k++] = sigma;
  }
  EXPECT_GT(sigma_of[0], 3 * sigma_of[1]);
}

TEST(PointCloudFit, CylinderFitIsExactWithoutNoise) {
  const Eigen::Isometry3d X_OC =
      MakePose({0, 0, 0}, Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const std::vector<Eigen::Vector3d> points =
      CylinderPoints(X_OC, 0.02, {kPi / 2, 0.03}, 0, 200, 3);
  const CylinderFit f = FitCylinder(points);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.radius_m, 0.02, 1e-8);
  EXPECT_LT(f.rms_m, 1e-8);
  for (const Eigen::Vector3d& p : points) EXPECT_NEAR(CylinderSurfaceDistance(f, p), 0, 1e-7);
}

TEST(PointCloudFit, RefineFromAPreviousFitMatchesAFreshFit) {
  const Eigen::Isometry3d X_OC =
      MakePose({0.01, 0, 0}, Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 1).normalized()));
  const std::vector<Eigen::Vector3d> all =
      CylinderPoints(X_OC, 0.02, {kPi / 2, 0.04}, 0.0002, 1200, 9);
  // The fit of the first 300 points is the start for all 1200 (the cloud grew).
  const CylinderFit early = FitCylinder(std::span<const Eigen::Vector3d>(all.data(), 300));
  ASSERT_TRUE(early.ok);
  const CylinderFit refined = RefineCylinder(all, early);
  const CylinderFit fresh = FitCylinder(all);
  ASSERT_TRUE(refined.ok);
  EXPECT_NEAR(refined.radius_m, fresh.radius_m, 1e-7);
  EXPECT_NEAR(refined.rms_m, fresh.rms_m, 1e-9);
  EXPECT_GT(std::abs(refined.axis_direction.dot(fresh.axis_direction)), 1 - 1e-9);
  EXPECT_LE(refined.iterations, fresh.iterations + 1);
  // No usable start: the fresh fit.
  EXPECT_NEAR(RefineCylinder(all, CylinderFit{}).radius_m, fresh.radius_m, 1e-12);
}

}  // namespace
}  // namespace vtp
