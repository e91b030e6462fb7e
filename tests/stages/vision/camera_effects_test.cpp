// CameraSim's camera effects (stages/camera_sim/camera_effects.h): each does what it says
// to the pixels and leaves the truth where it was.
#include "stages/camera_sim/camera_effects.h"

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "stages/camera_sim/camera_sim_model.h"
#include "stages/marker/marker_detector.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

CameraSimParams Flat() {
  CameraSimParams p;
  p.noise_sigma = 0;
  p.object.z_m = 0.5;
  for (PatchParams& patch : p.patches) patch.name.clear();
  return p;
}

cv::Mat Render(const CameraSimParams& p, CameraTruth* truth = nullptr) {
  ValidateParams(p);
  CameraSimModel model(p);
  cv::Mat image;
  CameraTruth t;
  model.Render(0, model.PosesAt(0), 0, 0, image, t);
  if (truth != nullptr) *truth = t;
  return image;
}

TEST(CameraEffects, VignettingAndGradientScaleTheBackgroundAsSpecified) {
  CameraSimParams p = Flat();
  p.effects.vignetting = 0.4;
  const cv::Mat vignetted = Render(p);
  const double centre = vignetted.at<std::uint8_t>(240, 100);  // background, mid-height
  const double corner = vignetted.at<std::uint8_t>(0, 0);
  const double dx = 100 - 319.5, r2 = 319.5 * 319.5 + 239.5 * 239.5;
  EXPECT_NEAR(centre, 100 * (1 - 0.4 * (dx * dx + 0.25) / r2), 1.0);
  EXPECT_NEAR(corner, 100 * (1 - 0.4), 1.0);

  p = Flat();
  p.effects.light_gradient = 0.5;
  const cv::Mat graded = Render(p);
  EXPECT_NEAR(graded.at<std::uint8_t>(10, 0), 50, 1.0);     // 1 - g at the left edge
  EXPECT_NEAR(graded.at<std::uint8_t>(10, 639), 150, 1.0);  // 1 + g at the right
}

TEST(CameraEffects, MotionBlurSmearsAlongItsDirectionAndKeepsTheCorners) {
  CameraSimParams p = Flat();
  CameraTruth truth;
  const cv::Mat sharp = Render(p, &truth);
  p.effects.motion_blur_px = 8;
  p.effects.motion_blur_angle_rad = 0;  // along x
  const cv::Mat blurred = Render(p);
  // A horizontal streak: the tag's left edge spreads over ~8 px in x, not in y.
  const int row = static_cast<int>(
      std::lround(0.5 * (truth.markers[0].corners_px[0].y() + truth.markers[0].corners_px[3].y())));
  const int x_edge = static_cast<int>(std::lround(truth.markers[0].corners_px[0].x()));
  const auto width_of_ramp = [&](const cv::Mat& image) {
    int ramp = 0;
    for (int x = x_edge - 10; x <= x_edge + 10; ++x) {
      const int v = image.at<std::uint8_t>(row, x);
      ramp += v > 40 && v < 200;  // between black and the white quiet zone
    }
    return ramp;
  };
  EXPECT_LE(width_of_ramp(sharp), 2);
  EXPECT_GE(width_of_ramp(blurred), 6);
  // A centred streak keeps the tag where it was: the corners found on the streaked image
  // average to the true centre (an 8 px streak over 6 px cells bends single corners by
  // about a pixel, as it does in a camera).
  MarkerDetectorOptions options;
  options.backend = MarkerBackend::kAprilTag;
  options.apriltag_quad_decimate = 1;
  MarkerDetector detector(options);
  std::vector<DetectedMarker> found;
  detector.Detect(blurred, cv::Rect(), found);
  ASSERT_EQ(found.size(), 1u);
  Eigen::Vector2d found_centre(0, 0), true_centre(0, 0);
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector2d c = truth.markers[0].corners_px[k];
    EXPECT_LT(std::hypot(found[0].corners[k].x - c.x(), found[0].corners[k].y - c.y()), 1.5) << k;
    found_centre += 0.25 * Eigen::Vector2d(found[0].corners[k].x, found[0].corners[k].y);
    true_centre += 0.25 * c;
  }
  EXPECT_LT((found_centre - true_centre).norm(), 0.3);
}

TEST(CameraEffects, JpegCompressesAtTheGivenQuality) {
  CameraSimParams p = Flat();
  p.noise_sigma = 3;
  const cv::Mat raw = Render(p);
  double previous_error = 0;
  for (int quality : {90, 60}) {
    p.effects.jpeg_quality = quality;
    const double error = cv::norm(Render(p), raw, cv::NORM_L2) / std::sqrt(raw.total());
    EXPECT_GT(error, previous_error) << quality;  // lower quality, larger error
    EXPECT_LT(error, 6) << quality;
    previous_error = error;
  }
  EXPECT_GT(previous_error, 0.5);
}

TEST(CameraEffects, FingerCoversTheMarkersRightPartOrLiesBesideIt) {
  CameraSimParams p = Flat();
  p.effects.finger_width_sides = 1;
  p.effects.finger_overlap = 0.2;  // covers the right fifth of the tag
  p.effects.finger_level = 45;
  CameraTruth truth;
  const cv::Mat over = Render(p, &truth);
  const auto& c = truth.markers[0].corners_px;
  // A point a tenth of a side in from the right side, at mid-height, is finger grey.
  const Eigen::Vector2d inside =
      0.5 * (c[1] + c[2]) + 0.1 * (0.5 * (c[0] + c[3]) - 0.5 * (c[1] + c[2]));
  EXPECT_NEAR(over.at<std::uint8_t>(static_cast<int>(std::lround(inside.y())),
                                    static_cast<int>(std::lround(inside.x()))),
              45, 2);
  // Below the tag, the finger reaches down to the image's bottom edge.
  const Eigen::Vector2d right_mid = 0.5 * (c[1] + c[2]) - 0.1 * (c[1] - c[0]);
  EXPECT_NEAR(over.at<std::uint8_t>(479, static_cast<int>(std::lround(right_mid.x()))), 45, 2);
  p.effects.finger_overlap = -0.2;  // in the quiet zone: the tag itself is untouched
  const cv::Mat beside = Render(p);
  p.effects.finger_width_sides = 0;
  const cv::Mat none = Render(p);
  const cv::Rect tag = cv::boundingRect(std::vector<cv::Point>{
      cv::Point(static_cast<int>(c[0].x()) + 2, static_cast<int>(c[0].y()) + 2),
      cv::Point(static_cast<int>(c[2].x()) - 2, static_cast<int>(c[2].y()) - 2)});
  EXPECT_EQ(cv::norm(beside(tag), none(tag), cv::NORM_INF), 0);
}

TEST(CameraEffects, OutOfRangeParametersAreRejectedByName) {
  CameraSimParams p = Flat();
  p.effects.jpeg_quality = 101;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "jpeg_quality", "jpeg_quality = 101");
  p = Flat();
  p.effects.vignetting = 0.95;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "vignetting", "vignetting = 0.95");
  p = Flat();
  p.effects.finger_overlap = 1.5;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "finger_overlap", "finger_overlap = 1.5");
}

}  // namespace
}  // namespace vtp
