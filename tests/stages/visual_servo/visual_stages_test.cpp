#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/config_error.h"
#include "stages/visual_servo/point_cloud.h"
#include "stages/visual_servo/visual_servo.h"
#include "tests/stages/visual_servo/kinematic_sim.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

using testing::Integrate;
using testing::MakePose;
using testing::StageHarness;

constexpr double kPi = std::numbers::pi;
constexpr std::int64_t kStepNs = 4'000'000;  // 250 Hz
constexpr double kDt = 0.004;

MarkerPose Object(const Eigen::Isometry3d& X_WO) {
  MarkerPose m;
  m.object.assign("tube");
  m.valid = true;
  m.has_world = true;
  m.X_WO = Pose3::FromIsometry(X_WO);
  return m;
}

SensorPose Sensor(const Eigen::Isometry3d& X_WS) {
  SensorPose s;
  s.frame.assign("left_sensor");
  s.base.assign("world");
  s.X_WS = Pose3::FromIsometry(X_WS);
  return s;
}

ContactSet Contact(const Eigen::Vector3d& p_c_S, double force_n = 1.0) {
  ContactSet c;
  c.count = 1;
  c.contacts[0].x_m = p_c_S.x();
  c.contacts[0].y_m = p_c_S.y();
  c.contacts[0].force_n = force_n;
  return c;
}

std::string Xyz(const Eigen::Vector3d& v) {
  return std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z());
}

/// One control step through the stage: feed the poses and a contact message, read the twist.
Twist Step(StageHarness& h, std::int64_t t_ns, const Eigen::Isometry3d& X_WO,
           const Eigen::Isometry3d& X_WS, const ContactSet& contacts) {
  h.SetTimeNs(t_ns);
  h.Feed("object", Object(X_WO), t_ns);
  h.Feed("sensor_pose", Sensor(X_WS), t_ns);
  h.Feed("contacts", contacts, t_ns);
  h.ProcessAll();
  const auto out = h.Drain<Twist>("twist");
  EXPECT_EQ(out.size(), 1u);
  return out.empty() ? Twist{} : out.back().payload;
}

TEST(VisualServoStage, ApproachConvergesThroughTheHarness) {
  VisualServoParams p;
  p.mode = "approach";
  p.approach_point_o_m = "0 0 0.01";
  p.approach_direction_o = "0 0 -1";
  p.standoff_m = 0.002;
  p.body_frame = "left_sensor";
  VisualServo servo(p);
  StageHarness h(servo);
  h.Watch<Twist>("twist");
  const Eigen::Isometry3d X_WO =
      MakePose({0.4, 0, 0.05}, Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  Eigen::Isometry3d X_WS = MakePose({0.3, 0.1, 0.25}, Eigen::AngleAxisd::Identity());
  Twist last;
  for (int i = 0; i < 3000; ++i) {  // 12 s: ~5 s at the 5 cm/s limit, then e^(-k t)
    last = Step(h, i * kStepNs, X_WO, X_WS, ContactSet{});
    Integrate(X_WS, last.linear_m_s, last.angular_rad_s, kDt);
  }
  EXPECT_EQ(last.body.view(), "left_sensor");
  EXPECT_EQ(last.base.view(), "world");
  EXPECT_EQ(last.expressed_in.view(), "world");
  const Eigen::Vector3d n_des = X_WO.linear() * Eigen::Vector3d(0, 0, -1);
  const Eigen::Vector3d goal = X_WO * Eigen::Vector3d(0, 0, 0.01) - 0.002 * n_des;
  EXPECT_LT((X_WS.translation() - goal).norm(), 1e-5);
  EXPECT_GT(X_WS.linear().col(2).dot(n_des), std::cos(1e-3));
  EXPECT_EQ(servo.invalid_ticks(), 0u);
}

TEST(VisualServoStage, MaintainAdjustSlidesTheContactToTheTarget) {
  // Object face z = 0 of O; the fingertip sensor presses down on it (normal −z of O).
  const Eigen::Isometry3d X_WO =
      MakePose({0.2, 0.1, 0.0}, Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  Eigen::Isometry3d X_WS =
      X_WO * MakePose({0.01, -0.01, 0.0}, Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d p_c_S(0.003, 0.002, 0);
  const Eigen::Vector3d target_O(-0.01, 0.015, 0.0);
  VisualServoParams p;
  p.mode = "maintain_adjust";
  p.contact_target_o_m = Xyz(target_O);
  VisualServo servo(p);
  StageHarness h(servo);
  h.Watch<Twist>("twist");
  for (int i = 0; i < 1500; ++i) {
    const Twist t = Step(h, i * kStepNs, X_WO, X_WS, Contact(p_c_S));
    EXPECT_NEAR(t.linear_m_s.dot(X_WS.linear().col(2)), 0, 1e-12);
    Integrate(X_WS, t.linear_m_s, t.angular_rad_s, kDt);
  }
  EXPECT_LT((X_WO.inverse() * (X_WS * p_c_S) - target_O).norm(), 1e-5);
}

TEST(VisualServoStage, InHandLatchesTheGraspAndMovesTheObject) {
  const Eigen::Isometry3d X_WO0 = MakePose({0.3, 0, 0.1}, Eigen::AngleAxisd::Identity());
  const Eigen::Isometry3d X_WS0 =
      MakePose({0.3, -0.02, 0.1}, Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()));
  Eigen::Isometry3d X_WS = X_WS0;
  const Eigen::Isometry3d X_SO = X_WS.inverse() * X_WO0;
  const Eigen::Vector3d p_c_S(0.001, -0.002, 0);
  VisualServoParams p;
  p.mode = "in_hand";
  p.object_target_xyz_m = "0.3 0 0.2";  // lift 10 cm, turn 30° about z
  p.object_target_quat_wxyz = "0.9659258 0 0 0.2588190";
  p.gains.max_speed_m_s = 0.1;
  VisualServo servo(p);
  StageHarness h(servo);
  h.Watch<Twist>("twist");
  for (int i = 0; i < 2500; ++i) {
    const Twist t = Step(h, i * kStepNs, X_WS * X_SO, X_WS, Contact(p_c_S));
    Integrate(X_WS, t.linear_m_s, t.angular_rad_s, kDt);
  }
  ASSERT_TRUE(servo.grasp_contact_O().has_value());
  // Latched at the first tick: p_c^o = X_OW·X_WS·p_c^s with the starting poses.
  EXPECT_LT((*servo.grasp_contact_O() - X_WO0.inverse() * (X_WS0 * p_c_S)).norm(), 1e-12);
  const Eigen::Isometry3d X_WO = X_WS * X_SO;
  EXPECT_LT((X_WO.translation() - Eigen::Vector3d(0.3, 0, 0.2)).norm(), 1e-5);
  EXPECT_NEAR(Eigen::AngleAxisd(X_WO.linear()).angle(), kPi / 6, 1e-5);
  EXPECT_NEAR(std::abs(Eigen::AngleAxisd(X_WO.linear()).axis().z()), 1.0, 1e-6);
  // The contact in the object frame is still the one latched.
  EXPECT_LT((X_WO.inverse() * (X_WS * p_c_S) - *servo.grasp_contact_O()).norm(), 1e-9);
}

TEST(VisualServoStage, ExploreSweepsAnSOnTheFace) {
  const Eigen::Isometry3d X_WO = MakePose({0.2, 0, 0}, Eigen::AngleAxisd::Identity());
  Eigen::Isometry3d X_WS = MakePose({0.2, 0, 0}, Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
  VisualServoParams p;
  p.mode = "explore";
  p.explore.amplitude_m = 0.003;
  p.explore.pitch_m = 0.01;
  p.explore.speed_m_s = 0.005;
  p.gains.position_gain_per_s = 10;
  VisualServo servo(p);
  StageHarness h(servo);
  h.Watch<Twist>("twist");
  int sign_changes = 0;
  double previous_y = 0;
  double max_abs_y = 0;
  for (int i = 0; i < 2000; ++i) {
    const Twist t = Step(h, i * kStepNs, X_WO, X_WS, Contact(Eigen::Vector3d::Zero()));
    Integrate(X_WS, t.linear_m_s, t.angular_rad_s, kDt);
    const double y = X_WS.translation().y();
    if (i > 0 && (y > 0) != (previous_y > 0)) ++sign_changes;
    previous_y = y;
    max_abs_y = std::max(max_abs_y, std::abs(y));
  }
  EXPECT_GE(sign_changes, 7);                             // 8 s at 2 s per S: two crossings per S
  EXPECT_LT(max_abs_y, 0.003 * 1.05);                     // bounded by the amplitude
  EXPECT_NEAR(X_WS.translation().x(), 0.2 + 0.04, 2e-4);  // 8 s at 5 mm/s along +x of O
}

TEST(VisualServoStage, MissingOrBadInputsGiveAZeroTwist) {
  VisualServoParams p;
  p.mode = "maintain_adjust";
  VisualServo servo(p);
  StageHarness h(servo);
  h.Watch<Twist>("twist");
  h.Feed("contacts", Contact({0.01, 0, 0}));
  h.ProcessAll();  // no poses yet
  auto out = h.Drain<Twist>("twist");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].payload.linear_m_s, Eigen::Vector3d::Zero());
  EXPECT_EQ(servo.invalid_ticks(), 1u);

  // No contact in a mode that needs one.
  const Eigen::Isometry3d X = MakePose({0, 0, 0.1}, Eigen::AngleAxisd::Identity());
  Twist t = Step(h, kStepNs, X, Eigen::Isometry3d::Identity(), ContactSet{});
  EXPECT_EQ(t.linear_m_s, Eigen::Vector3d::Zero());
  EXPECT_EQ(servo.invalid_ticks(), 2u);

  // A non-finite pose is counted as bad input, not used.
  MarkerPose bad = Object(X);
  bad.X_WO.translation_m.x() = NAN;
  h.Feed("object", bad);
  h.Feed("contacts", Contact({0.01, 0, 0}));
  h.ProcessAll();
  out = h.Drain<Twist>("twist");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].payload.linear_m_s.allFinite());
  EXPECT_EQ(out[0].payload.linear_m_s, Eigen::Vector3d::Zero());
  EXPECT_EQ(servo.metrics().bad_inputs.Get(), 1u);

  // A pose without the world frame is not usable either.
  MarkerPose camera_only = Object(X);
  camera_only.has_world = false;
  h.Feed("object", camera_only);
  h.Feed("contacts", Contact({0.01, 0, 0}));
  h.ProcessAll();
  EXPECT_EQ(h.Drain<Twist>("twist").at(0).payload.linear_m_s, Eigen::Vector3d::Zero());
  EXPECT_EQ(servo.invalid_ticks(), 4u);

  // A non-finite contact: bad input, zero twist.
  h.Feed("object", Object(X));
  h.Feed("contacts", Contact({NAN, 0, 0}));
  h.ProcessAll();
  EXPECT_EQ(h.Drain<Twist>("twist").at(0).payload.linear_m_s, Eigen::Vector3d::Zero());
  EXPECT_EQ(servo.metrics().bad_inputs.Get(), 2u);
  EXPECT_EQ(servo.invalid_ticks(), 5u);
}

// ---- PointCloud ----

/// A fingertip palpating a known cylinder (radius 20 mm, axis along y of O): for each
/// surface point, a sensor pose whose contact p_c^s lands there, normal into the surface,
/// offset along the normal by the noise.
struct Palpation {
  Eigen::Isometry3d X_WO;
  std::vector<Eigen::Isometry3d> X_WS;
  std::vector<Eigen::Vector3d> p_c_S;
  std::vector<Eigen::Vector3d> surface_O;
};

Palpation Palpate(int n, double noise_m, unsigned seed) {
  Palpation p;
  p.X_WO =
      MakePose({0.4, -0.1, 0.2}, Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 1, 0).normalized()));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> contact(-0.01, 0.01);
  std::normal_distribution<double> noise(0, noise_m);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / n;
    // S-shaped sweep: along the axis 40 mm, around it ±50°.
    const double along = -0.02 + 0.04 * t;
    const double angle = (50 * kPi / 180) * std::sin(2 * kPi * 4 * t);
    const Eigen::Vector3d outward_O(std::cos(angle), 0, std::sin(angle));
    const Eigen::Vector3d surface_O = 0.02 * outward_O + Eigen::Vector3d(0, along, 0);
    // Sensor normal (z_S) points into the object: −outward.
    Eigen::Isometry3d X_OS = Eigen::Isometry3d::Identity();
    X_OS.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), -outward_O).toRotationMatrix();
    const Eigen::Vector3d p_c_S(contact(rng), contact(rng), 0);
    X_OS.translation() = surface_O + noise(rng) * outward_O - X_OS.linear() * p_c_S;
    p.X_WS.push_back(p.X_WO * X_OS);
    p.p_c_S.push_back(p_c_S);
    p.surface_O.push_back(surface_O);
  }
  return p;
}

TEST(PointCloudStage, RegistersContactsIntoTheObjectFrame) {
  PointCloudParams params;
  params.primitive = "none";
  params.publish_every = 1;
  params.min_spacing_m = 0;
  PointCloudStage stage(params);
  StageHarness h(stage);
  h.Watch<PointCloud>("cloud");
  const Palpation p = Palpate(3, 0, 1);
  for (int i = 0; i < 3; ++i) {
    h.Feed("object", Object(p.X_WO));
    h.Feed("sensor_pose", Sensor(p.X_WS[static_cast<std::size_t>(i)]));
    h.Feed("contacts", Contact(p.p_c_S[static_cast<std::size_t>(i)]));
    h.ProcessAll();
  }
  const auto clouds = h.Drain<PointCloud>("cloud");
  ASSERT_EQ(clouds.size(), 3u);
  const PointCloud& c = clouds.back().payload;
  EXPECT_EQ(c.frame.view(), "object");
  ASSERT_EQ(c.count, 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((c.points_m[static_cast<std::size_t>(i)].cast<double>() -
               p.surface_O[static_cast<std::size_t>(i)])
                  .norm(),
              1e-6);
  }
  EXPECT_EQ(c.primitive, PointCloud::Primitive::kNone);
}

TEST(PointCloudStage, CylinderFromNoisyPalpationMeetsTheIssueBar) {
  PointCloudParams params;
  params.primitive = "cylinder";
  params.publish_every = 100;
  params.min_spacing_m = 0.0005;
  PointCloudStage stage(params);
  StageHarness h(stage);
  h.Watch<PointCloud>("cloud");
  const int n = 1500;
  const Palpation p = Palpate(n, 0.0002, 5);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    h.SetTimeNs(i * kStepNs);
    h.Feed("object", Object(p.X_WO));
    h.Feed("sensor_pose", Sensor(p.X_WS[k]));
    h.Feed("contacts", Contact(p.p_c_S[k]));
    h.ProcessAll();
    if (i % 10 == 0) {  // a resting contact repeated: refused by the spacing rule
      h.Feed("contacts", Contact(p.p_c_S[k]));
      h.ProcessAll();
    }
  }
  const auto clouds = h.Drain<PointCloud>("cloud");
  EXPECT_EQ(clouds.size(), static_cast<std::size_t>((n + n / 10) / 100));
  EXPECT_GE(stage.too_close(), static_cast<std::uint64_t>(n / 10));
  const PointCloud& c = clouds.back().payload;
  ASSERT_EQ(c.primitive, PointCloud::Primitive::kCylinder);
  EXPECT_GT(c.count, 500);  // measured 557 of 1500 (the spacing rule drops the rest)
  const double radius = c.primitive_parameters[6];
  // The issue's bar is 3 % and 0.5 mm; the test holds 2x the published figures
  // (docs/fusion.md: -0.33 %, RMS 0.225 mm; 0.2 mm of it is the contacts' noise).
  EXPECT_LT(std::abs(radius - 0.02) / 0.02, 0.0066) << radius;
  EXPECT_LE(c.surface_rms_error_m, 0.00045);
  const Eigen::Vector3d axis(c.primitive_parameters[3], c.primitive_parameters[4],
                             c.primitive_parameters[5]);
  EXPECT_GT(std::abs(axis.y()), std::cos(2 * kPi / 180));  // the axis of O's y
  std::printf("PointCloud stage: %d points, radius %.4f mm (%.2f %%), rms %.4f mm\n", c.count,
              radius * 1e3, 100 * (radius - 0.02) / 0.02, c.surface_rms_error_m * 1e3);
}

TEST(PointCloudStage, PlaneAndSkippedMessages) {
  PointCloudParams params;
  params.primitive = "plane";
  params.publish_every = 4;
  PointCloudStage stage(params);
  StageHarness h(stage);
  h.Watch<PointCloud>("cloud");
  h.Feed("contacts", Contact({0, 0, 0}));  // no poses yet: skipped
  h.ProcessAll();
  EXPECT_EQ(stage.skipped_messages(), 1u);
  const Eigen::Isometry3d X_WO =
      MakePose({0, 0, 0.5}, Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  h.Feed("object", Object(X_WO));
  for (int i = 0; i < 7; ++i) {  // a flat sensor lying on the face z = 0 of O
    const Eigen::Isometry3d X_WS =
        X_WO * MakePose({0.003 * i, 0.002 * (i % 3), 0}, Eigen::AngleAxisd::Identity());
    h.Feed("sensor_pose", Sensor(X_WS));
    ContactSet set = Contact({0.001, 0.004, 0});
    set.count = 2;
    set.contacts[1].x_m = -0.004;
    set.contacts[1].y_m = 0.002;
    set.contacts[1].force_n = 0.5;
    h.Feed("contacts", set);
    h.ProcessAll();
  }
  const auto clouds = h.Drain<PointCloud>("cloud");
  ASSERT_EQ(clouds.size(), 2u);  // 8 messages, every 4th
  const PointCloud& c = clouds.back().payload;
  ASSERT_EQ(c.primitive, PointCloud::Primitive::kPlane);
  EXPECT_NEAR(std::abs(c.primitive_parameters[2]), 1.0, 1e-9);  // normal z of O
  EXPECT_NEAR(c.primitive_parameters[3], 0.0, 1e-9);
  EXPECT_LT(c.surface_rms_error_m, 1e-6);
  EXPECT_EQ(c.count, 14);  // 2 contacts × 7 messages with poses
}

}  // namespace
}  // namespace vtp
