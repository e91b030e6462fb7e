// The PlantSim stage through the harness: commands in, tactile frames, contact truth,
// plant truth and sensor poses out; the rendered frames agree with the plant's contact
// geometry, exactly in the tactile model's truth and through ContactFeatures' real
// segmentation and centroid.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stages/plant/plant_sim.h"
#include "stages/tactile/contact_features.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

constexpr std::int64_t kPeriodNs = 4'000'000;  // 250 Hz

PlantParams IdealParams() {
  PlantParams p;
  p.ideal = true;
  return p;
}

struct PlantRun {
  explicit PlantRun(const PlantParams& p) : sim(p), h(sim) {
    h.Watch<TactileFrame>("tactile_left");
    h.Watch<TactileFrame>("tactile_right");
    h.Watch<ContactTruth>("contact_truth_left");
    h.Watch<ContactTruth>("contact_truth_right");
    h.Watch<PlantTruth>("truth");
    h.Watch<SensorPose>("sensor_pose_left");
    h.Watch<SensorPose>("sensor_pose_right");
    h.Watch<MarkerPose>("object_pose");
  }
  void Steps(int n) {
    for (int i = 0; i < n; ++i) {
      h.SetTimeNs(t_ns);
      h.Process();
      t_ns += kPeriodNs;
    }
  }
  PlantSim sim;
  testing::StageHarness h;
  std::int64_t t_ns = 0;
};

/// Contacts found by the real segmentation in an ideal array's raw frame: calibrated
/// pressure from its counts (baseline 100 counts, 4000 counts/N on a 5 mm taxel = 10 Pa
/// per count), ContactFeatures with a fixed threshold.
ContactSet SegmentIdealFrame(const TactileFrame& raw, double threshold_pa) {
  TactileFrame pressure = raw;
  pressure.unit = TactileUnit::kPressurePa;
  for (int i = 0; i < raw.size(); ++i) {
    pressure.values[static_cast<std::size_t>(i)] =
        (raw.values[static_cast<std::size_t>(i)] - 100) * 10;
  }
  ContactFeaturesParams fp;
  fp.threshold_pa = threshold_pa;
  fp.noise_frames = 0;
  ContactFeatureExtractor extractor(fp, kMaxTaxels);
  ContactSet set;
  ContactEventBuffer events;
  EXPECT_EQ(extractor.Update(TaxelGrid::Of(pressure), 0, set, events),
            ContactFeatureExtractor::Result::kOk);
  return set;
}

TEST(PlantSim, PublishesEveryOutputEachStepFromTheInitialState) {
  PlantRun r(IdealParams());
  r.Steps(3);
  const auto truth = r.h.Drain<PlantTruth>("truth");
  ASSERT_EQ(truth.size(), 3u);
  EXPECT_EQ(truth[0].payload.time_s, 0.0);
  EXPECT_NEAR(truth[2].payload.time_s, 0.008, 1e-15);
  EXPECT_EQ(truth[2].origin_ns, 2 * kPeriodNs);
  EXPECT_EQ(r.h.Drain<TactileFrame>("tactile_left").size(), 3u);
  EXPECT_EQ(r.h.Drain<TactileFrame>("tactile_right").size(), 3u);
  const auto pose = r.h.Drain<SensorPose>("sensor_pose_left");
  ASSERT_EQ(pose.size(), 3u);
  EXPECT_EQ(pose[0].payload.frame.view(), "sensor_left");
  // The pad's centre is at (0, 0.03, 0.05) with x_S = x_W, y_S = z_W; SensorPose's origin
  // is the centre of taxel (0, 0), 7.5 pitches from it along −x_S and −y_S.
  EXPECT_LT((pose[0].payload.X_WS.translation_m - Eigen::Vector3d(-0.0375, 0.03, 0.0125)).norm(),
            1e-15);
  const auto frame = r.h.Drain<TactileFrame>("tactile_left");
  EXPECT_TRUE(frame.empty());  // drained above
}

TEST(PlantSim, FollowsTheLatestTwistAndGripperCommand) {
  PlantRun r(IdealParams());
  r.Steps(1);
  Twist twist;
  twist.linear_m_s = Eigen::Vector3d(0.02, 0, 0);
  r.h.Feed("twist", twist);
  PlantCommand close;
  close.v_gripper_m_s = -0.01;
  r.h.Feed("gripper", close);
  r.Steps(100);  // 0.4 s
  const auto truth = r.h.Drain<PlantTruth>("truth");
  EXPECT_NEAR(truth.back().payload.X_WT.translation_m.x(), 0.02 * 0.4, 1e-12);
  EXPECT_NEAR(truth.back().payload.opening_m, 0.06 - 0.01 * 0.4, 1e-12);
}

TEST(PlantSim, NonFiniteTwistIsCountedAndIgnored) {
  PlantRun r(IdealParams());
  Twist bad;
  bad.linear_m_s = Eigen::Vector3d(NAN, 0, 0);
  r.h.Feed("twist", bad);
  r.Steps(3);
  EXPECT_EQ(r.sim.metrics().bad_inputs.Get(), 1u);  // one bad message, held for two steps
  const auto truth = r.h.Drain<PlantTruth>("truth");
  EXPECT_TRUE(truth.back().payload.X_WT.translation_m.allFinite());
  Twist stranger;
  stranger.body.assign("elbow");  // not a frame of the gripper
  stranger.linear_m_s = Eigen::Vector3d(0.01, 0, 0);
  r.h.Feed("twist", stranger);
  r.Steps(2);
  EXPECT_EQ(r.sim.metrics().bad_inputs.Get(), 2u);
  EXPECT_EQ(r.h.Drain<PlantTruth>("truth").back().payload.X_WT.translation_m,
            truth.back().payload.X_WT.translation_m);
}

// A sensor frame's twist (what TwistFusion publishes) moves that sensor's origin at its
// linear velocity while the whole gripper turns at its angular velocity.
TEST(PlantSim, SensorFrameTwistMovesThatSensorsOrigin) {
  PlantRun r(IdealParams());
  r.Steps(1);
  const Eigen::Vector3d p0 =
      r.h.Drain<SensorPose>("sensor_pose_left").back().payload.X_WS.translation_m;
  Twist t;
  t.body.assign("sensor_left");
  t.linear_m_s = Eigen::Vector3d(0.01, -0.02, 0.005);
  t.angular_rad_s = Eigen::Vector3d(0, 0, 0.5);
  r.h.Feed("twist", t);
  r.Steps(50);  // 0.2 s
  const Eigen::Vector3d p1 =
      r.h.Drain<SensorPose>("sensor_pose_left").back().payload.X_WS.translation_m;
  // The origin moves on a circle's chord as the frame turns; to first order v·t.
  EXPECT_LT((p1 - p0 - 0.2 * t.linear_m_s).norm(), 1e-9 + 0.2 * 0.2 * 0.5 * 0.03);
  const PlantTruth end = r.h.Drain<PlantTruth>("truth").back().payload;
  EXPECT_NEAR(Eigen::AngleAxisd(end.X_WT.rotation).angle(), 0.1, 1e-9);
}

// The grasp supervisor's command: v_tool along a = −y_T, the opening at twice
// v_gripper, and roll about the left sensor's y through the tool origin without contact.
TEST(PlantSim, GraspCommandMovesToolAlongTheGraspAxisAndOpensAtTwiceVGripper) {
  PlantRun r(IdealParams());
  r.Steps(1);
  const PlantTruth start = r.h.Drain<PlantTruth>("truth").back().payload;
  GripperCommand g;
  g.v_tool_m_s = 0.004;
  g.approach_speed_m_s = 0.001;
  g.v_gripper_m_s = 0.002;
  r.h.Feed("grasp", g);
  r.Steps(100);  // 0.4 s
  const PlantTruth end = r.h.Drain<PlantTruth>("truth").back().payload;
  const Eigen::Vector3d a_W = -(start.X_WT.rotation * Eigen::Vector3d::UnitY());
  EXPECT_LT((end.X_WT.translation_m - start.X_WT.translation_m - 0.4 * 0.005 * a_W).norm(), 1e-12);
  EXPECT_NEAR(end.opening_m - start.opening_m, 0.4 * 2 * 0.002, 1e-12);
  g.stop = true;
  r.h.Feed("grasp", g);
  r.Steps(10);
  EXPECT_EQ(r.h.Drain<PlantTruth>("truth").back().payload.X_WT.translation_m,
            end.X_WT.translation_m);
}

TEST(PlantSim, TactileFramesRenderThePlantsContact) {
  PlantParams p = IdealParams();
  p.tool_x_m = 0.007;           // the line sits off the array's centre, between columns
  p.tool_z_m = 0.08;            // and the pad overhangs the object's top: the clip shows in y
  p.line_half_width_m = 0.006;  // wider than the 5 mm pitch, so the centroid interpolates
  PlantRun r(p);
  PlantCommand close;
  close.v_gripper_m_s = -0.01;
  r.h.Feed("gripper", close);
  r.Steps(601);  // 2.4 s: 2 mm penetration, 2 N per finger
  const PlantTruth plant = r.h.Drain<PlantTruth>("truth").back().payload;
  const auto frames = r.h.Drain<TactileFrame>("tactile_left");
  const auto truths = r.h.Drain<ContactTruth>("contact_truth_left");
  const PlantContactTruth& c = plant.contacts[0];
  ASSERT_TRUE(c.in_contact);
  EXPECT_NEAR(c.normal_force_n, 2.0, 1e-9);
  EXPECT_NEAR(c.x_m, 0.0375 - 0.007, 1e-12);
  // The pad spans z ∈ [40, 120] mm, the object [0, 100] mm: the line is the 60 mm
  // overlap, centred 10 mm below the tool (left sensor: y_S = z_T).
  EXPECT_NEAR(c.line_length_m, 0.06, 1e-12);
  EXPECT_NEAR(c.y_m, 0.0375 - 0.01, 1e-12);

  // The tactile model's exact truth is the plant's contact.
  const ContactTruth& tt = truths.back().payload;
  ASSERT_EQ(tt.count, 1);
  EXPECT_NEAR(tt.contacts[0].force_n, c.normal_force_n, 1e-6 * c.normal_force_n);
  EXPECT_NEAR(tt.contacts[0].x_m, c.x_m, 1e-9);
  EXPECT_NEAR(tt.contacts[0].y_m, c.y_m, 1e-9);
  EXPECT_GT(plant.contacts[0].area_m2, 0);

  // Through the real segmentation.
  const ContactSet set = SegmentIdealFrame(frames.back().payload, 150);
  ASSERT_EQ(set.count, 1);
  EXPECT_NEAR(set.contacts[0].force_n, c.normal_force_n, 0.03 * c.normal_force_n);
  EXPECT_NEAR(set.contacts[0].x_m, c.x_m, 0.3e-3);
  EXPECT_NEAR(set.contacts[0].y_m, c.y_m, 0.3e-3);
  EXPECT_NEAR(std::abs(set.contacts[0].orientation_rad), M_PI / 2, 0.05);
}

TEST(PlantSim, CylindricalFingertipRendersTheContactAtItsArcLength) {
  PlantParams p = IdealParams();
  p.fingertip = "cylinder";  // radius 0: 16 columns × 5 mm once round, ρ ≈ 12.7 mm
  p.tool_x_m = 0.003;
  p.opening_m = 0.038;
  PlantRun r(p);
  r.Steps(1);
  const PlantContactTruth c = r.h.Drain<PlantTruth>("truth").back().payload.contacts[0];
  const auto frames = r.h.Drain<TactileFrame>("tactile_left");
  const ContactTruth tt = r.h.Drain<ContactTruth>("contact_truth_left").back().payload;
  ASSERT_TRUE(c.in_contact);
  EXPECT_EQ(frames.back().payload.layout, TactileLayout::kCylinder);
  EXPECT_NEAR(frames.back().payload.radius_m, r.sim.model().fingertip_radius_m(), 1e-15);
  EXPECT_LT(c.x_m, 0.0375);  // the object sits behind the crest: α < 0
  ASSERT_EQ(tt.count, 1);
  EXPECT_NEAR(tt.contacts[0].x_m, c.x_m, 1e-9);
  EXPECT_NEAR(tt.contacts[0].force_n, c.normal_force_n, 1e-6 * c.normal_force_n);
}

TEST(PlantSim, TactileAndObjectPoseEveryNthStep) {
  PlantParams p = IdealParams();
  p.tactile_every = 5;
  PlantRun r(p);
  r.Steps(10);
  EXPECT_EQ(r.h.Drain<TactileFrame>("tactile_left").size(), 2u);
  EXPECT_EQ(r.h.Drain<PlantTruth>("truth").size(), 10u);
  const auto poses = r.h.Drain<MarkerPose>("object_pose");  // every 8th: steps 0 and 8
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[1].origin_ns, 8 * kPeriodNs);
  EXPECT_TRUE(poses[1].payload.valid && poses[1].payload.has_world);
  EXPECT_NEAR(poses[1].payload.X_WO.translation_m.z(), 0.05, 1e-15);
}

TEST(PlantSim, PrismFaceIsRenderedWithItsExactForceAndFoundByContactFeatures) {
  PlantParams p = IdealParams();
  p.object = "prism";  // 40 mm square at mid-height, faces inclined 0.05 rad: a wedge contact
  PlantRun r(p);
  PlantCommand close;
  close.v_gripper_m_s = -0.01;
  r.h.Feed("gripper", close);
  r.Steps(525);  // 2.1 s: the pads reach the wider base after 1.6 s
  const PlantTruth plant = r.h.Drain<PlantTruth>("truth").back().payload;
  const PlantContactTruth& c = plant.contacts[0];
  ASSERT_TRUE(c.in_contact);
  EXPECT_GT(c.normal_force_n, 0.3);
  EXPECT_NEAR(plant.contacts[1].normal_force_n, c.normal_force_n, 1e-9);
  // The tactile truth is the face's exact integral, and the taxels hold all of it.
  const ContactTruth tt = r.h.Drain<ContactTruth>("contact_truth_left").back().payload;
  ASSERT_EQ(tt.count, 1);
  EXPECT_NEAR(tt.contacts[0].force_n, c.normal_force_n, 1e-12);
  double on_taxels = 0;
  for (double f : r.sim.tactile_model(0).TaxelForces()) on_taxels += f;
  EXPECT_NEAR(on_taxels, c.normal_force_n, 1e-9);
  // Through the real segmentation.
  const ContactSet set =
      SegmentIdealFrame(r.h.Drain<TactileFrame>("tactile_left").back().payload, 50);
  ASSERT_EQ(set.count, 1);
  EXPECT_NEAR(set.contacts[0].force_n, c.normal_force_n, 0.03 * c.normal_force_n);
  EXPECT_NEAR(set.contacts[0].x_m, c.x_m, 0.3e-3);
  EXPECT_NEAR(set.contacts[0].y_m, c.y_m, 0.5e-3);
  EXPECT_LT(c.y_m, 0.0375);  // pressed at the base, below the pad's centre
}

}  // namespace
}  // namespace vtp
