// CameraSim: rendered markers and patches sit where the truth says; determinism; pooling.
#include "stages/sim/camera_sim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "stages/sim/camera_sim_model.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

CameraSimParams MarkerScene() {
  CameraSimParams p;  // 640x480, f = 600 px, 40 mm AprilTag 36h11 at 0.5 m
  p.noise_sigma = 0;
  p.patches[0].name = "";
  return p;
}

/// Detects markers with cv::aruco in `image`. CORNER_REFINE_APRILTAG reports corners
/// +0.5 px off OpenCV's pixel convention (libapriltag's), which is taken off here;
/// CORNER_REFINE_SUBPIX is biased inward on a marker's convex corners (~0.2 px here).
void Detect(const cv::Mat& image, cv::aruco::PREDEFINED_DICTIONARY_NAME dict, int method,
            std::vector<int>& ids, std::vector<std::vector<cv::Point2f>>& corners) {
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = method;
  params->cornerRefinementWinSize = 2;  // ~0.3 cell
  params->cornerRefinementMinAccuracy = 0.001;
  params->cornerRefinementMaxIterations = 100;
  cv::aruco::detectMarkers(image, cv::aruco::getPredefinedDictionary(dict), corners, ids, params);
  if (method == cv::aruco::CORNER_REFINE_APRILTAG) {
    for (auto& marker : corners) {
      for (cv::Point2f& c : marker) c -= cv::Point2f(0.5f, 0.5f);
    }
  }
}

double CornerRms(const std::vector<cv::Point2f>& detected, const CameraTruth::Marker& truth) {
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d d(
        detected[static_cast<std::size_t>(i)].x - truth.corners_px[static_cast<std::size_t>(i)].x(),
        detected[static_cast<std::size_t>(i)].y -
            truth.corners_px[static_cast<std::size_t>(i)].y());
    sum += d.squaredNorm();
  }
  return std::sqrt(sum / 4);
}

TEST(CameraSimModel, DetectedMarkerCornersMatchTruthAtHalfMetre) {
  for (const double yaw : {0.0, 0.3}) {
    for (const double pitch : {0.0, 0.4}) {
      CameraSimParams p = MarkerScene();
      p.object.x_m = 0.013;
      p.object.y_m = -0.021;
      p.object.yaw_rad = yaw;
      p.object.pitch_rad = pitch;
      CameraSimModel model(p);
      cv::Mat image;
      CameraTruth truth;
      model.Render(0, model.PosesAt(0), 0, 0, image, truth);
      ASSERT_EQ(truth.marker_count, 1);
      ASSERT_TRUE(truth.markers[0].visible);
      std::vector<int> ids;
      std::vector<std::vector<cv::Point2f>> corners;
      Detect(image, cv::aruco::DICT_APRILTAG_36h11, cv::aruco::CORNER_REFINE_SUBPIX, ids, corners);
      ASSERT_EQ(ids.size(), 1u) << "yaw " << yaw << " pitch " << pitch;
      EXPECT_EQ(ids[0], 0);
      // cv::aruco's own corner bias (cornerSubPix pulls a convex corner inward by ~0.2 px
      // on a 6 px cell) dominates: the renderer's own accuracy is checked by the edge fit.
      EXPECT_LT(CornerRms(corners[0], truth.markers[0]), 0.3)
          << "yaw " << yaw << " pitch " << pitch;
    }
  }
}

TEST(CameraSimModel, PatchFoundByTemplateMatchAtTruthCentre) {
  CameraSimParams p;
  p.noise_sigma = 0;
  p.patches[0].size_m = 0.03;  // 36 px at 0.5 m
  p.object.motion = "linear";
  p.object.velocity_x_m_s = 0.01;
  p.object.velocity_y_m_s = 0.004;
  CameraSimModel model(p);
  cv::Mat first, later;
  CameraTruth truth0, truth1;
  model.Render(0, model.PosesAt(0), 0, 0, first, truth0);
  model.Render(0, model.PosesAt(0.5), 0.5, 15, later, truth1);
  const Eigen::Vector2d c0 = truth0.patches[0].center_px;
  // A 24 px template centred on the frame-0 truth, searched in the later frame.
  const int half = 12;
  const cv::Point tl(static_cast<int>(std::lround(c0.x())) - half,
                     static_cast<int>(std::lround(c0.y())) - half);
  const cv::Mat templ = first(cv::Rect(tl.x, tl.y, 2 * half, 2 * half));
  cv::Mat score;
  cv::matchTemplate(later, templ, score, cv::TM_SQDIFF);
  cv::Point best;
  cv::minMaxLoc(score, nullptr, nullptr, &best, nullptr);
  // Sub-pixel: parabola through the SSD minimum's neighbours.
  auto refine = [&](float m, float z, float p) { return 0.5 * (m - p) / (m - 2 * z + p); };
  const double dx = refine(score.at<float>(best.y, best.x - 1), score.at<float>(best.y, best.x),
                           score.at<float>(best.y, best.x + 1));
  const double dy = refine(score.at<float>(best.y - 1, best.x), score.at<float>(best.y, best.x),
                           score.at<float>(best.y + 1, best.x));
  const Eigen::Vector2d found(best.x + dx + (c0.x() - tl.x), best.y + dy + (c0.y() - tl.y));
  const Eigen::Vector2d expected = truth1.patches[0].center_px;
  EXPECT_GT((expected - c0).norm(), 5);  // it did move
  EXPECT_LT((found - expected).norm(), 0.5) << found.transpose() << " vs " << expected.transpose();
}

TEST(CameraSim, StageEmitsPooledFramesAndTruth) {
  CameraSimParams p;
  p.stereo = true;
  CameraSim sim(p);
  testing::StageHarness h(sim);
  h.Watch<CameraFrame>("frames");
  h.Watch<CameraFrame>("frames_right");
  h.Watch<CameraTruth>("truth");
  h.Watch<CameraTruth>("truth_right");
  for (int i = 0; i < 5; ++i) {
    h.SetTimeNs(i * sim.period_ns());
    h.Process();
  }
  auto left = h.Drain<CameraFrame>("frames");
  auto right = h.Drain<CameraFrame>("frames_right");
  auto truth = h.Drain<CameraTruth>("truth_right");
  ASSERT_EQ(left.size(), 5u);
  ASSERT_EQ(right.size(), 5u);
  ASSERT_EQ(truth.size(), 5u);
  EXPECT_EQ(left[0].payload.camera_id, 0u);
  EXPECT_EQ(right[0].payload.camera_id, 1u);
  EXPECT_EQ(right[0].payload.intrinsics.name.view(), "sim_right");
  EXPECT_EQ(left[4].payload.index, 4);
  EXPECT_EQ(left[0].payload.image.width(), 640);
  EXPECT_NEAR(truth[0].payload.X_WC.translation_m.x(), 0.1, 1e-12);
  EXPECT_EQ(sim.pool(0).stats().acquired, 5u);
  EXPECT_EQ(sim.dropped_frames(), 0u);
}

}  // namespace
}  // namespace vtp
