// Convergence basin of the coarse-to-fine inverse-compositional SSD tracker, and
// re-acquisition beyond it. 32 px templates of the ArUco tutorial photograph, 3 pyramid
// levels: the initial guess is the true warp moved by r px in each of 8 directions; a
// trial converges when the tracker says so and its centre is within 0.25 px of the truth.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "stages/ssd/ssd_patch_tracker.h"
#include "stages/ssd/ssd_warp.h"
#include "tests/stages/vision/ssd_test_images.h"

namespace vtp::ssd {
namespace {

using testing::AffineAbout;
using testing::LoadPhoto;
using testing::PhotoBoxes;
using testing::WarpImage;

// Fraction of the 8 directions × 6 patches that converge from an offset of radius_px.
double ConvergenceRate(const cv::Mat& photo, WarpKind kind, double radius_px) {
  int ok = 0;
  int trials = 0;
  for (const cv::Rect& box : PhotoBoxes(32)) {
    const double cx = box.x + 15.5;
    const double cy = box.y + 15.5;
    // The live image differs from the template by a small affine motion too.
    const Eigen::Matrix3d A = AffineAbout(cx, cy, 0.03, 1.02, 0.0, 0.0, 0.0);
    const cv::Mat moved = WarpImage(photo, A);
    const Eigen::Matrix3d truth = A * TranslationMatrix(box.x, box.y);
    for (int d = 0; d < 8; ++d) {
      const double angle = d * M_PI / 4;
      SsdOptions options;
      options.warp = kind;
      options.pyramid_levels = 3;
      options.search_radius_px = 0;  // the Gauss–Newton basin alone
      options.margin_px = 40;
      options.predict_motion = false;
      SsdPatchTracker tracker(options);
      tracker.Init(photo, box);
      tracker.SetWarp(TranslationMatrix(radius_px * std::cos(angle), radius_px * std::sin(angle)) *
                      truth);
      const SsdPatchResult& r = tracker.Track(moved);
      const Eigen::Vector2d true_centre = ApplyWarp(truth, Eigen::Vector2d(15.5, 15.5));
      ok += r.converged && (r.center_px - true_centre).norm() < 0.25;
      ++trials;
    }
  }
  return double(ok) / trials;
}

// The largest tested radius up to which every radius converges in ≥ 95 % of the trials.
double MeasureRadius(const cv::Mat& photo, WarpKind kind) {
  double radius = 0;
  std::printf("convergence, %s warp, 32 px, 3 levels:", std::string(WarpKindName(kind)).c_str());
  for (double r = 2; r <= 24; r += 2) {
    const double rate = ConvergenceRate(photo, kind, r);
    std::printf(" %.0fpx:%.0f%%", r, 100 * rate);
    if (rate < 0.95) break;
    radius = r;
  }
  std::printf(" -> radius %.0f px\n", radius);
  return radius;
}

TEST(SsdConvergence, RadiusAtLeast8PxFor32PxTemplatesAnd3Levels) {
  const cv::Mat photo = LoadPhoto();
  ASSERT_FALSE(photo.empty());
  for (WarpKind kind : {WarpKind::kTranslation, WarpKind::kSimilarity, WarpKind::kAffine}) {
    EXPECT_GE(ConvergenceRate(photo, kind, 8), 0.95) << WarpKindName(kind);
    const double radius = MeasureRadius(photo, kind);
    RecordProperty(std::string(WarpKindName(kind)) + "_radius_px", std::to_string(radius));
    EXPECT_GE(radius, 8) << WarpKindName(kind);
  }
}

TEST(SsdConvergence, OnePyramidLevelHasASmallerBasin) {
  // The pyramid is what buys the radius: a single level of a 32 px patch of this photo
  // does not converge at 8 px.
  const cv::Mat photo = LoadPhoto();
  int ok = 0;
  for (const cv::Rect& box : PhotoBoxes(32)) {
    SsdOptions options;
    options.warp = WarpKind::kTranslation;
    options.pyramid_levels = 1;
    options.search_radius_px = 0;
    options.margin_px = 40;
    SsdPatchTracker tracker(options);
    tracker.Init(photo, box);
    for (int d = 0; d < 8; ++d) {
      const double angle = d * M_PI / 4;
      tracker.SetWarp(TranslationMatrix(box.x + 8 * std::cos(angle), box.y + 8 * std::sin(angle)));
      const SsdPatchResult& r = tracker.Track(photo);
      ok +=
          r.converged && (r.center_px - Eigen::Vector2d(box.x + 15.5, box.y + 15.5)).norm() < 0.25;
    }
  }
  EXPECT_LT(ok, 0.95 * 48);
}

TEST(SsdReacquisition, FindsThePatchAfterAJumpBeyondTheBasin) {
  const cv::Mat photo = LoadPhoto();
  const cv::Rect box = PhotoBoxes(32)[0];
  // The scene jumps by 30 px (beyond the basin measured above) between two frames.
  const Eigen::Matrix3d jump = AffineAbout(0, 0, 0, 1, 0, -30, 22);
  const cv::Mat jumped = WarpImage(photo, jump);
  const Eigen::Vector2d truth = ApplyWarp(jump, Eigen::Vector2d(box.x + 15.5, box.y + 15.5));

  SsdOptions options;
  options.warp = WarpKind::kAffine;
  options.search_radius_px = 48;
  SsdPatchTracker tracker(options);
  tracker.Init(photo, box);
  const SsdPatchResult& first = tracker.Track(photo);
  EXPECT_FALSE(first.reacquired);
  EXPECT_TRUE(first.converged);
  const SsdPatchResult& r = tracker.Track(jumped);
  EXPECT_TRUE(r.reacquired);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.center_px - truth).norm(), 0.05);

  // Without the search, the same jump is not recovered, and the tracker says so
  // (keeping its previous estimate).
  options.search_radius_px = 0;
  SsdPatchTracker blind(options);
  blind.Init(photo, box);
  const SsdPatchResult& lost = blind.Track(jumped);
  EXPECT_FALSE(lost.converged);
  EXPECT_FALSE(lost.reacquired);
  EXPECT_GT((lost.center_px - truth).norm(), 10);
}

TEST(SsdReacquisition, SearchesInTheRectifiedFrameOfARotatedPatch) {
  // The patch has turned by 25° and scaled by 1.1 while tracked; then it jumps. The
  // search runs in the image rectified by the current warp, so the axis-aligned template
  // still matches.
  const cv::Mat photo = LoadPhoto();
  const cv::Rect box = PhotoBoxes(64)[0];
  const double cx = box.x + 31.5;
  const double cy = box.y + 31.5;
  SsdOptions options;
  options.warp = WarpKind::kSimilarity;
  options.search_radius_px = 96;
  options.predict_motion = false;
  SsdPatchTracker tracker(options);
  tracker.Init(photo, box);
  for (int k = 1; k <= 5; ++k) {
    const cv::Mat frame = WarpImage(photo, AffineAbout(cx, cy, 0.0873 * k, 1 + 0.02 * k, 0, 0, 0));
    ASSERT_TRUE(tracker.Track(frame).converged) << "step " << k;
  }
  const Eigen::Matrix3d A = AffineAbout(cx, cy, 0.436, 1.1, 0, 70, -55);
  const SsdPatchResult& r = tracker.Track(WarpImage(photo, A));
  EXPECT_TRUE(r.reacquired);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.center_px - ApplyWarp(A, Eigen::Vector2d(cx, cy))).norm(), 0.1);
  EXPECT_NEAR(r.parameters[2], 0.436, 0.01);
  EXPECT_NEAR(r.parameters[3], 1.1, 0.01);
}

}  // namespace
}  // namespace vtp::ssd
