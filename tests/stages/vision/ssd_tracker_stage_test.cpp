// The SsdTracker stage through the harness: CameraSim frames in, TrackedPatches out,
// checked against CameraSim's truth; templates from files; bad input and configuration.

#include "stages/ssd/ssd_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/camera_sim/camera_sim.h"
#include "stages/ssd/ssd_warp.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

struct Recording {
  std::vector<Message<CameraFrame>> frames;
  std::vector<Message<CameraTruth>> truth;
};

// Two textured patches on an object moving on a circle, 60 frames.
Recording Record(int frames) {
  CameraSimParams p;
  p.patches[0].name = "left_tip";
  p.patches[0].size_m = 0.03;
  p.patches[0].texels = 12;
  p.patches[0].trajectory.x_m = -0.05;
  p.patches[1].name = "right_tip";
  p.patches[1].size_m = 0.03;
  p.patches[1].texels = 12;
  p.patches[1].trajectory.x_m = 0.05;
  p.object.motion = "circular";
  p.object.radius_m = 0.015;
  p.object.period_s = 2;
  p.pool_slots = frames + 1;
  CameraSim sim(p);
  testing::StageHarness h(sim);
  h.Watch<CameraFrame>("frames");
  h.Watch<CameraTruth>("truth");
  for (int i = 0; i < frames; ++i) {
    h.SetTimeNs(i * sim.period_ns());
    h.Process();
  }
  return {h.Drain<CameraFrame>("frames"), h.Drain<CameraTruth>("truth")};
}

// The 32 px box centred (to the pixel) on patch k's frame-0 truth, and its centre.
cv::Rect BoxOn(const CameraTruth& truth0, int k, Eigen::Vector2d& centre) {
  const Eigen::Vector2d c = truth0.patches[k].center_px;
  const cv::Rect box(static_cast<int>(std::lround(c.x())) - 16,
                     static_cast<int>(std::lround(c.y())) - 16, 32, 32);
  centre = Eigen::Vector2d(box.x + 15.5, box.y + 15.5);
  return box;
}

std::string BoxText(const std::string& name, const cv::Rect& b) {
  return name + ":" + std::to_string(b.x) + "," + std::to_string(b.y) + "," +
         std::to_string(b.width) + "," + std::to_string(b.height);
}

TEST(SsdTrackerStage, TracksTwoNamedPatchesOfCameraSim) {
  const Recording rec = Record(60);
  ASSERT_EQ(rec.frames.size(), 60u);
  const CameraTruth& truth0 = rec.truth[0].payload;
  Eigen::Vector2d c0[2];
  const cv::Rect box0 = BoxOn(truth0, 0, c0[0]);
  const cv::Rect box1 = BoxOn(truth0, 1, c0[1]);

  SsdTrackerParams params;
  params.patches = BoxText("left_tip", box0) + "; " + BoxText("right_tip", box1);
  params.warp = "similarity";
  SsdTracker stage(params);
  testing::StageHarness h(stage);
  h.Watch<TrackedPatches>("patches");
  for (const auto& m : rec.frames) h.Feed("frames", m.payload, m.origin_ns);
  h.ProcessAll();
  const auto out = h.Drain<TrackedPatches>("patches");
  ASSERT_EQ(out.size(), rec.frames.size());
  double worst = 0;
  for (std::size_t f = 0; f < out.size(); ++f) {
    const TrackedPatches& tp = out[f].payload;
    EXPECT_EQ(out[f].origin_ns, rec.frames[f].origin_ns);
    ASSERT_EQ(tp.count, 2);
    EXPECT_EQ(tp.patches[0].name.view(), "left_tip");
    EXPECT_EQ(tp.patches[1].name.view(), "right_tip");
    for (int k = 0; k < 2; ++k) {
      const TrackedPatches::Patch& patch = tp.patches[k];
      EXPECT_EQ(patch.warp, WarpKind::kSimilarity);
      EXPECT_TRUE(patch.converged) << "frame " << f << " patch " << k;
      const Eigen::Vector2d expected =
          ssd::ApplyWarp(rec.truth[f].payload.patches[k].H_from_first, c0[k]);
      worst = std::max(worst, (patch.center_px - expected).norm());
      // The published parameters describe the same warp as the centre.
      const Eigen::Matrix3d H = ssd::MatrixFromParameters(patch.warp, patch.parameters);
      EXPECT_LT((ssd::ApplyWarp(H, Eigen::Vector2d(15.5, 15.5)) - patch.center_px).norm(), 1e-9);
    }
  }
  EXPECT_LT(worst, 0.1);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 0u);
}

TEST(SsdTrackerStage, TemplateFromAFileIsLocatedInTheFirstFrame) {
  const Recording rec = Record(20);
  Eigen::Vector2d c0;
  const cv::Rect box = BoxOn(rec.truth[0].payload, 1, c0);
  const std::string path = testing::TempPath("template.png");
  ASSERT_TRUE(cv::imwrite(path, rec.frames[0].payload.image.View()(box)));

  SsdTrackerParams params;
  params.patches = "";
  params.template_files = "tip:" + path;
  params.warp = "translation";
  SsdTracker stage(params);
  testing::StageHarness h(stage);
  h.Watch<TrackedPatches>("patches");
  for (const auto& m : rec.frames) h.Feed("frames", m.payload, m.origin_ns);
  h.ProcessAll();
  const auto out = h.Drain<TrackedPatches>("patches");
  ASSERT_EQ(out.size(), rec.frames.size());
  EXPECT_EQ(out[0].payload.patches[0].name.view(), "tip");
  EXPECT_LT((out[0].payload.patches[0].center_px - c0).norm(), 1e-9);  // found where it was cut
  const auto& last = out.back().payload.patches[0];
  const Eigen::Vector2d expected =
      ssd::ApplyWarp(rec.truth.back().payload.patches[1].H_from_first, c0);
  EXPECT_TRUE(last.converged);
  EXPECT_LT((last.center_px - expected).norm(), 0.1);
  std::remove(path.c_str());
}

TEST(SsdTrackerStage, WrongSizeFramesAreCountedAndSkipped) {
  const Recording rec = Record(3);
  SsdTrackerParams params;  // the default patch, the centre of 640 × 480
  SsdTracker stage(params);
  testing::StageHarness h(stage);
  h.Watch<TrackedPatches>("patches");
  h.Feed("frames", rec.frames[0].payload);
  CameraFrame small;
  auto pool = ImagePool::Create({320, 240, 1}, 1);
  small.image = pool->Acquire();
  small.image.View().setTo(cv::Scalar(0));
  h.Feed("frames", small);
  h.Feed("frames", CameraFrame{});  // no image at all
  h.Feed("frames", rec.frames[1].payload);
  h.ProcessAll();
  EXPECT_EQ(h.Drain<TrackedPatches>("patches").size(), 2u);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 2u);
}

TEST(SsdTrackerStage, ConfigurationErrorsNameTheProblem) {
  SsdTrackerParams p;
  p.warp = "projective";
  EXPECT_CONFIG_ERROR(
      ValidateParams(p), "warp",
      "warp = \"projective\": must be translation, similarity, affine or homography");
  p = {};
  p.pyramid_levels = 7;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "pyramid_levels", "pyramid_levels = 7: must be in [1, 6]");
  p = {};
  p.max_iterations = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "max_iterations",
                      "max_iterations = 0: must be in [1, 500]");
  p = {};
  p.epsilon_px = 10;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "epsilon_px",
                      "epsilon_px = 10: must be finite and < 10 px");
  p = {};
  p.reacquire_residual = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "reacquire_residual",
                      "reacquire_residual = 0: must be finite and > 0");
  p = {};
  p.search_radius_px = 513;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "search_radius_px",
                      "search_radius_px = 513: must be in [0, 512] px");
  p = {};
  p.margin_px = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "margin_px", "margin_px = -1: must be in [0, 512] px");
  p = {};
  p.patches = "a:1,2,3";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patches", "entry 1 'a:1,2,3'");
  p.patches = "a:1,2,32,32;a:5,5,32,32";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patches", "used twice");
  p.patches = "";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patches", "at least one patch");
  p.patches = "0,0,8,8;8,0,8,8;16,0,8,8;24,0,8,8;32,0,8,8;40,0,8,8;48,0,8,8;56,0,8,8;64,0,8,8";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patches", "at most 8");
  p = {};
  p.template_files = "t:";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "template_files", "expected [name:]path");

  // A box outside the first frame: the graph stops with the patch's name.
  const Recording rec = Record(1);
  SsdTrackerParams outside;
  outside.patches = "edge:620,100,32,32";
  SsdTracker stage(outside);
  testing::StageHarness h(stage);
  h.Feed("frames", rec.frames[0].payload);
  try {
    h.Process();
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("patch 'edge'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not inside"), std::string::npos) << e.what();
  }

  SsdTrackerParams missing;
  missing.template_files = "t:/nonexistent/template.png";
  SsdTracker bad_file(missing);
  EXPECT_THROW(bad_file.Start(), ConfigError);
}

}  // namespace
}  // namespace vtp
