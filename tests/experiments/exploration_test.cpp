// graphs/seed_exploration.yaml: S-shaped palpation of a cylinder builds a tactile point
// cloud. Judged against the TRUE cylinder (the plant's: radius 20 mm, axis z_O through
// O, the object frame the cloud is in): the fitted radius within 3 %, the points' RMS
// distance to the true surface at most 0.5 mm, the fitted axis within 1 mm of the true
// axis and within 2° of its direction. PointCloud's own fit residual is printed beside.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "tests/experiments/experiment_run.h"

namespace vtp {
namespace {

constexpr double kRadiusM = 0.02;  // graphs/seed_exploration.yaml: object_radius_m

struct TrueCylinderError {
  double rms_m = 0, mean_m = 0, worst_m = 0;  ///< points' signed distance to the true surface
  double axis_offset_m = 0;   ///< fitted axis line to the true axis, at O's mid-height
  double axis_angle_deg = 0;  ///< fitted axis direction against z_O
};

/// The true cylinder in the object frame O (PlantSim: O on the axis at mid-height, the
/// axis z_O): a point's distance to the surface is hypot(x, y) − r.
TrueCylinderError AgainstTheTrueCylinder(const PointCloud& c) {
  TrueCylinderError e;
  double sum2 = 0, sum = 0;
  for (int i = 0; i < c.count; ++i) {
    const Eigen::Vector3d p = c.points_m[i].cast<double>();
    const double d = std::hypot(p.x(), p.y()) - kRadiusM;
    sum += d;
    sum2 += d * d;
    e.worst_m = std::max(e.worst_m, std::abs(d));
  }
  if (c.count > 0) {
    e.mean_m = sum / c.count;
    e.rms_m = std::sqrt(sum2 / c.count);
  }
  const Eigen::Vector3d a0(c.primitive_parameters[0], c.primitive_parameters[1],
                           c.primitive_parameters[2]);
  Eigen::Vector3d dir(c.primitive_parameters[3], c.primitive_parameters[4],
                      c.primitive_parameters[5]);
  dir.normalize();
  e.axis_angle_deg = std::acos(std::min(1.0, std::abs(dir.z()))) * 180 / M_PI;
  // Where the fitted axis crosses z_O = 0 (it is near z_O: dir.z() is far from 0).
  const Eigen::Vector3d at_mid = a0 - (a0.z() / dir.z()) * dir;
  e.axis_offset_m = std::hypot(at_mid.x(), at_mid.y());
  return e;
}

/// One palpation run of the graph (with `overrides`), judged against the true cylinder.
struct Palpation {
  std::string failure;
  double swept_rad = 0, force_min_n = 0, force_max_n = 0;
  PointCloud cloud;
  double radius_error = 0;  ///< (fitted − true) / true
  TrueCylinderError truth;
};

Palpation Palpate(const std::map<std::string, std::string>& overrides) {
  const testing::ExperimentRun run = testing::RunExperiment(
      "graphs/seed_exploration.yaml", 40, overrides,
      {{"plant.truth", "truth"}, {"cloud.cloud", "cloud"}, {"fusion.twist", "twist"}});
  Palpation r;
  r.failure = run.failure;
  if (!r.failure.empty()) return r;
  if (!run.probe->has_cloud) {
    r.failure = "no cloud published";
    return r;
  }
  // How far round the cylinder the pad went (the contact normal's azimuth), and the force.
  double az_min = 1e9, az_max = -1e9;
  r.force_min_n = 1e9;
  for (const PlantTruth& t : run.probe->truths) {
    if (t.time_s < 3 || !t.contacts[0].in_contact) continue;
    const Eigen::Vector3d n = t.contacts[0].normal_W;
    const double az = std::atan2(-n.x(), -n.y());
    az_min = std::min(az_min, az);
    az_max = std::max(az_max, az);
    r.force_min_n = std::min(r.force_min_n, t.contacts[0].normal_force_n);
    r.force_max_n = std::max(r.force_max_n, t.contacts[0].normal_force_n);
  }
  r.swept_rad = az_max - az_min;
  r.cloud = run.probe->last_cloud;
  r.radius_error = (r.cloud.primitive_parameters[6] - kRadiusM) / kRadiusM;
  r.truth = AgainstTheTrueCylinder(r.cloud);
  std::printf(
      "exploration: swept %.1f deg round the cylinder, force %.2f..%.2f N; cloud %d "
      "points, radius %.3f mm (%+.2f %%); against the true cylinder: RMS surface error "
      "%.3f mm (mean %+.3f mm, outward positive), worst %.3f mm, fitted axis %.3f mm from "
      "the true axis at mid-height, %.3f deg off its direction; PointCloud's own fit "
      "residual %.3f mm\n",
      r.swept_rad * 180 / M_PI, r.force_min_n, r.force_max_n, r.cloud.count,
      1e3 * r.cloud.primitive_parameters[6], 100 * r.radius_error, 1e3 * r.truth.rms_m,
      1e3 * r.truth.mean_m, 1e3 * r.truth.worst_m, 1e3 * r.truth.axis_offset_m,
      r.truth.axis_angle_deg, 1e3 * r.cloud.surface_rms_error_m);
  return r;
}

TEST(SeedExploration, PalpationFitsTheCylinderWithin3PercentAndHalfAMillimetre) {
  const Palpation r = Palpate({});
  ASSERT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.cloud.primitive, PointCloud::Primitive::kCylinder);
  EXPECT_GE(r.cloud.count, 100);
  EXPECT_GE(r.swept_rad, 30 * M_PI / 180);  // a real patch, not a line
  // The pad's force stays near its 1 N set point all the way (measured 0.93..1.08 N).
  EXPECT_GT(r.force_min_n, 0.8);
  EXPECT_LT(r.force_max_n, 1.2);
  // The criteria (radius 3 %, RMS 0.5 mm) hold with room; the bounds are 2x the
  // published figures (docs/experiments.md): 0.220 mm, 0.205 mm, 0.146 deg; the radius's
  // +0.15 % is one draw of seeds 1-11's -1.27 .. +1.39 %, and its bound, 1 %, is published.
  EXPECT_LE(std::abs(r.radius_error), 0.01);
  EXPECT_LE(r.truth.rms_m, 0.44e-3);
  EXPECT_LE(r.truth.axis_offset_m, 0.41e-3);
  EXPECT_LE(r.truth.axis_angle_deg, 0.29);
}

// One run is one path of the loop: the camera's noise seed sends the palpation along
// another. Five more seeds, each judged against the true cylinder; the bounds are 2x the
// worst of seeds 1-11 with either marker backend (docs/experiments.md: radius 1.39 %,
// RMS 0.220 mm, axis 0.457 mm and 0.308 deg).
TEST(SeedExploration, EveryCameraSeedFitsTheCylinderWithin3Percent) {
  double worst_radius = 0, worst_rms_m = 0;
  for (const int seed : {2, 3, 4, 5, 6}) {
    SCOPED_TRACE("camera.seed " + std::to_string(seed));
    const Palpation r = Palpate({{"camera.seed", std::to_string(seed)}});
    ASSERT_TRUE(r.failure.empty()) << r.failure;
    EXPECT_GE(r.cloud.count, 100);
    EXPECT_GT(r.force_min_n, 0.8);
    EXPECT_LE(std::abs(r.radius_error), 0.0278);
    EXPECT_LE(r.truth.rms_m, 0.44e-3);
    EXPECT_LE(r.truth.axis_offset_m, 0.91e-3);
    EXPECT_LE(r.truth.axis_angle_deg, 0.62);
    worst_radius = std::max(worst_radius, std::abs(r.radius_error));
    worst_rms_m = std::max(worst_rms_m, r.truth.rms_m);
  }
  std::printf("exploration over camera seeds 2-6: worst radius %.2f %%, worst RMS %.3f mm\n",
              100 * worst_radius, 1e3 * worst_rms_m);
}

// The same run with PointCloud registering in the plant's exact object pose
// (PlantSim.object_pose) instead of MarkerPose's: what is left is the pad's compliance.
// The contact points lie F/k inside the surface (1 N / 5000 N/m = 0.2 mm), so against
// the true cylinder the exact pose is hardly closer (measured RMS 0.186 mm, mean
// −0.185 mm, radius −0.70 %, against the marker's 0.220 mm and −0.162 mm), though
// PointCloud's own residual is far smaller (0.012 mm against 0.147 mm).
TEST(SeedExploration, WithTheExactObjectPoseThePointsLieTheCompliancesDepthInside) {
  const testing::ExperimentRun run = testing::RunExperiment(
      "graphs/seed_exploration.yaml", 40, {}, {{"cloud.cloud", "cloud"}}, [](YAML::Node& root) {
        YAML::Node kept(YAML::NodeType::Sequence);
        for (const YAML::Node& c : root["connections"]) {
          if (c["to"].as<std::string>() != "cloud.object") kept.push_back(c);
        }
        root["connections"] = kept;
        testing::Connect(root, "plant.object_pose", "cloud.object", 8, "drop_oldest");
      });
  ASSERT_TRUE(run.failure.empty()) << run.failure;
  ASSERT_TRUE(run.probe->has_cloud);
  const PointCloud& c = run.probe->last_cloud;
  const TrueCylinderError truth = AgainstTheTrueCylinder(c);
  std::printf(
      "exploration, exact pose: cloud %d points, radius %.3f mm; against the true cylinder: "
      "RMS %.3f mm (mean %+.3f mm), worst %.3f mm, axis %.3f mm / %.3f deg off; PointCloud's "
      "own residual %.3f mm\n",
      c.count, 1e3 * c.primitive_parameters[6], 1e3 * truth.rms_m, 1e3 * truth.mean_m,
      1e3 * truth.worst_m, 1e3 * truth.axis_offset_m, truth.axis_angle_deg,
      1e3 * c.surface_rms_error_m);
  EXPECT_EQ(c.primitive, PointCloud::Primitive::kCylinder);
  EXPECT_GE(c.count, 100);
  EXPECT_LT(truth.mean_m, -0.15e-3);  // inside, by about F/k
  EXPECT_GT(truth.mean_m, -0.3e-3);
  EXPECT_LE(truth.rms_m, 0.37e-3);             // measured 0.186 mm
  EXPECT_LE(truth.worst_m, 0.42e-3);           // measured 0.207 mm: no path's outliers
  EXPECT_LE(truth.axis_offset_m, 0.098e-3);    // measured 0.049 mm
  EXPECT_LE(truth.axis_angle_deg, 0.21);       // measured 0.107 deg
  EXPECT_LE(c.surface_rms_error_m, 0.024e-3);  // measured 0.012 mm
}

}  // namespace
}  // namespace vtp
