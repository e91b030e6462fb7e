// SsdPatchTracker recovers known warps of a real photograph (the ArUco tutorial photo):
// every warp kind, from the patch's unwarped position as the initial guess.

#include <gtest/gtest.h>

#include <cmath>

#include "stages/ssd/ssd_patch_tracker.h"
#include "stages/ssd/ssd_pyramid.h"
#include "stages/ssd/ssd_warp.h"
#include "tests/stages/vision/ssd_test_images.h"

namespace vtp::ssd {
namespace {

using testing::AffineAbout;
using testing::LoadPhoto;
using testing::PhotoBoxes;
using testing::WarpImage;

// Largest distance between where two warps put the template's corners and centre, px.
double WarpDistancePx(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, int w, int h) {
  double d = 0;
  for (const Eigen::Vector2d& x :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(w - 1, 0), Eigen::Vector2d(0, h - 1),
        Eigen::Vector2d(w - 1, h - 1), Eigen::Vector2d(0.5 * (w - 1), 0.5 * (h - 1))}) {
    d = std::max(d, (ApplyWarp(a, x) - ApplyWarp(b, x)).norm());
  }
  return d;
}

// Tolerances. The photograph is sharp (aliased marker edges, JPEG), and the warped copy
// is made with cubic interpolation while the tracker samples bilinearly: that mismatch,
// not the optimizer, sets the floor (on a copy blurred by σ = 1 px the errors are a third
// of these). Measured worst cases: similarity 0.09 px, affine 0.11 px (32 px) and 0.07 px
// (64 px), homography 0.21 px; RMS residuals 7-13 grey levels.
struct Case {
  WarpKind kind;
  int side;
  double corner_tolerance_px;
};

class PhotoWarpTest : public ::testing::TestWithParam<Case> {};

TEST_P(PhotoWarpTest, RecoversKnownWarp) {
  const Case c = GetParam();
  const cv::Mat photo = LoadPhoto();
  ASSERT_FALSE(photo.empty());
  int checked = 0;
  for (const cv::Rect& box : PhotoBoxes(c.side)) {
    const double cx = box.x + 0.5 * (box.width - 1);
    const double cy = box.y + 0.5 * (box.height - 1);
    // The motion each kind can express, about the patch centre: 3 px and 2 px of
    // translation, then 6° and 5 % (similarity), a shear of 0.06 (affine), and
    // perspective (homography).
    Eigen::Matrix3d A = AffineAbout(cx, cy, 0, 1, 0, 3.0, -2.0);
    if (c.kind == WarpKind::kSimilarity) A = AffineAbout(cx, cy, 0.10, 1.05, 0, 3.0, -2.0);
    if (c.kind == WarpKind::kAffine) A = AffineAbout(cx, cy, 0.10, 1.05, 0.06, 3.0, -2.0);
    if (c.kind == WarpKind::kHomography) {
      Eigen::Matrix3d p = Eigen::Matrix3d::Identity();
      p(2, 0) = 4e-4;
      p(2, 1) = -3e-4;
      const Eigen::Matrix3d to_centre = TranslationMatrix(-cx, -cy);
      A = AffineAbout(cx, cy, 0.10, 1.05, 0.06, 3.0, -2.0) * to_centre.inverse() * p * to_centre;
    }
    const cv::Mat moved = WarpImage(photo, A);
    SsdOptions options;
    options.warp = c.kind;
    options.reacquire_residual = 1e9;  // the GN solution itself, no search
    SsdPatchTracker tracker(options);
    tracker.Init(photo, box);
    const SsdPatchResult& r = tracker.Track(moved);
    const Eigen::Matrix3d truth = A * TranslationMatrix(box.x, box.y);
    const double error_px = WarpDistancePx(r.H_tl, truth, box.width, box.height);
    EXPECT_TRUE(r.converged) << "box " << box << " residual " << r.residual;
    EXPECT_LT(error_px, c.corner_tolerance_px) << "box " << box;
    EXPECT_LT(r.residual, 15.0) << "box " << box;
    // The published parameters agree with the truth's.
    const std::array<double, 8> p = r.parameters;
    const std::array<double, 8> q = ParametersFromMatrix(c.kind, truth / truth(2, 2));
    if (c.kind == WarpKind::kSimilarity) {
      EXPECT_NEAR(p[2], 0.10, 4e-3);  // angle, rad
      EXPECT_NEAR(p[3], 1.05, 4e-3);  // scale
    }
    if (c.kind == WarpKind::kAffine) {
      for (int i : {0, 1, 3, 4}) EXPECT_NEAR(p[i], q[i], 6e-3) << "a" << i;
      for (int i : {2, 5}) EXPECT_NEAR(p[i], q[i], c.corner_tolerance_px) << "t" << i;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

INSTANTIATE_TEST_SUITE_P(Kinds, PhotoWarpTest,
                         ::testing::Values(Case{WarpKind::kTranslation, 32, 0.01},
                                           Case{WarpKind::kSimilarity, 32, 0.15},
                                           Case{WarpKind::kAffine, 32, 0.15},
                                           Case{WarpKind::kAffine, 64, 0.1},
                                           Case{WarpKind::kHomography, 64, 0.3}));

TEST(PhotoWarp, NormalizationRecoversUnderGainAndOffset) {
  const cv::Mat photo = LoadPhoto();
  const cv::Rect box = PhotoBoxes(32)[0];
  const double cx = box.x + 15.5;
  const double cy = box.y + 15.5;
  const Eigen::Matrix3d A = AffineAbout(cx, cy, 0.05, 1.0, 0, 2.0, 1.5);
  cv::Mat moved = WarpImage(photo, A);
  moved.convertTo(moved, CV_8U, 0.7, 30);  // illumination change
  SsdOptions options;
  options.warp = WarpKind::kAffine;
  options.normalize = true;
  SsdPatchTracker tracker(options);
  tracker.Init(photo, box);
  const SsdPatchResult& r = tracker.Track(moved);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(WarpDistancePx(r.H_tl, A * TranslationMatrix(box.x, box.y), 32, 32), 0.15);
  EXPECT_LT(r.residual, 15.0);
}

TEST(PhotoWarp, ColourFramesTrackLikeGrey) {
  const cv::Mat colour = cv::imread(testing::kPhotoPath, cv::IMREAD_COLOR);
  ASSERT_FALSE(colour.empty());
  const cv::Rect box = PhotoBoxes(32)[1];
  const Eigen::Matrix3d A = AffineAbout(box.x + 15.5, box.y + 15.5, 0, 1, 0, -2.5, 1.25);
  SsdOptions options;
  options.warp = WarpKind::kTranslation;
  SsdPatchTracker tracker(options);
  tracker.Init(colour, box);
  const SsdPatchResult& r = tracker.Track(WarpImage(colour, A));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.parameters[0], box.x - 2.5, 0.1);
  EXPECT_NEAR(r.parameters[1], box.y + 1.25, 0.1);
}

TEST(PhotoWarp, BadBoxesAreClearErrors) {
  const cv::Mat photo = LoadPhoto();
  SsdPatchTracker tracker(SsdOptions{});
  EXPECT_THROW(tracker.Init(photo, cv::Rect(630, 10, 32, 32)), std::invalid_argument);
  EXPECT_THROW(tracker.Init(photo, cv::Rect(10, 10, 4, 32)), std::invalid_argument);
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(128));
  try {
    tracker.Init(flat, cv::Rect(10, 10, 32, 32));
    ADD_FAILURE() << "a flat patch was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("too little texture"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vtp::ssd

namespace vtp::ssd {
namespace {

TEST(SsdPyramid, PyrDownMatchesOpenCv) {
  const cv::Mat photo = testing::LoadPhoto();
  std::vector<int> row;
  for (const cv::Rect& r : {cv::Rect(0, 0, 640, 480), cv::Rect(101, 57, 87, 93),
                            cv::Rect(5, 5, 3, 2), cv::Rect(300, 200, 1, 1)}) {
    const cv::Mat src = photo(r);
    cv::Mat expected;
    cv::pyrDown(src, expected);
    cv::Mat got(expected.size(), CV_8UC1);
    PyrDown(src, got, row);
    EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0) << r;
  }
}

}  // namespace
}  // namespace vtp::ssd

namespace vtp::ssd {
namespace {

// The sampler's fast paths (affine: SSE2, four pixels at a time; homography) and its
// checked path agree with plain double-precision bilinear interpolation.
TEST(SsdPyramid, WarpedGridSamplesAreBilinear) {
  const cv::Mat photo = testing::LoadPhoto();
  const auto reference = [&](double x, double y) {
    const int ix = static_cast<int>(std::floor(x));
    const int iy = static_cast<int>(std::floor(y));
    if (ix < 0 || iy < 0 || ix >= photo.cols - 1 || iy >= photo.rows - 1) return -1.0;
    const double fx = x - ix;
    const double fy = y - iy;
    const auto p = [&](int r, int c) { return double(photo.at<std::uint8_t>(r, c)); };
    return (1 - fy) * ((1 - fx) * p(iy, ix) + fx * p(iy, ix + 1)) +
           fy * ((1 - fx) * p(iy + 1, ix) + fx * p(iy + 1, ix + 1));
  };
  Eigen::Matrix3d affine;
  affine << 0.98, -0.21, 320.3, 0.19, 1.03, 240.7, 0, 0, 1;
  Eigen::Matrix3d projective = affine;
  projective(2, 0) = 3e-4;
  projective(2, 1) = -2e-4;
  Eigen::Matrix3d off_edge = affine;
  off_edge(0, 2) = 5.2;  // partly outside: the checked path
  for (const auto& [G, proj] :
       {std::pair{affine, false}, std::pair{projective, true}, std::pair{off_edge, false}}) {
    const int w = 37;
    const int h = 23;
    std::vector<float> out(w * h);
    const int outside = SampleWarpedGrid(photo, G, proj, w, h, out.data());
    int expected_outside = 0;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        const Eigen::Vector3d u = G * Eigen::Vector3d(i - 18.0, j - 11.0, 1);
        const double want = reference(u.x() / u.z(), u.y() / u.z());
        expected_outside += want < 0;
        EXPECT_NEAR(out[j * w + i], want, 0.02) << i << "," << j;
      }
    }
    EXPECT_EQ(outside, expected_outside);
  }
}

}  // namespace
}  // namespace vtp::ssd
