// graphs/seed_exploration.yaml: S-shaped palpation of a cylinder builds a tactile point
// cloud; the fitted radius is within 3 % of the true 20 mm and the RMS surface error is
// at most 0.5 mm.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/experiments/experiment_run.h"

namespace vtp {
namespace {

constexpr double kRadiusM = 0.02;

TEST(SeedExploration, PalpationFitsTheCylinderWithin3PercentAndHalfAMillimetre) {
  const testing::ExperimentRun run = testing::RunExperiment(
      "graphs/seed_exploration.yaml", 40, {},
      {{"plant.truth", "truth"}, {"cloud.cloud", "cloud"}, {"fusion.twist", "twist"}});
  ASSERT_TRUE(run.failure.empty()) << run.failure;
  const auto& probe = *run.probe;
  // How far round the cylinder the pad went (the contact normal's azimuth), and the force.
  double az_min = 1e9, az_max = -1e9, f_min = 1e9, f_max = 0;
  for (const PlantTruth& t : probe.truths) {
    if (t.time_s < 3 || !t.contacts[0].in_contact) continue;
    const Eigen::Vector3d n = t.contacts[0].normal_W;
    const double az = std::atan2(-n.x(), -n.y());
    az_min = std::min(az_min, az);
    az_max = std::max(az_max, az);
    f_min = std::min(f_min, t.contacts[0].normal_force_n);
    f_max = std::max(f_max, t.contacts[0].normal_force_n);
  }
  ASSERT_TRUE(probe.has_cloud);
  const PointCloud& c = probe.last_cloud;
  const double radius = c.primitive_parameters[6];
  std::printf(
      "exploration: swept %.1f deg round the cylinder, force %.2f..%.2f N; cloud %d "
      "points, radius %.3f mm (%+.2f %%), RMS surface error %.3f mm\n",
      (az_max - az_min) * 180 / M_PI, f_min, f_max, c.count, 1e3 * radius,
      100 * (radius - kRadiusM) / kRadiusM, 1e3 * c.surface_rms_error_m);
  EXPECT_EQ(c.primitive, PointCloud::Primitive::kCylinder);
  EXPECT_GE(c.count, 100);
  EXPECT_GE(az_max - az_min, 30 * M_PI / 180);  // a real patch, not a line
  EXPECT_NEAR(radius, kRadiusM, 0.03 * kRadiusM);
  EXPECT_LE(c.surface_rms_error_m, 0.5e-3);
}

}  // namespace
}  // namespace vtp
