// How finely CameraSim's image holds a marker edge's position: each pixel averages S x S
// point samples, so with S = 2 a sharp edge moves the image only when it crosses a
// sample, and the edge-refined corners (which read what the image holds) follow a
// sawtooth of +-1/8 px with the edge's sub-pixel position. With S = 4 the image holds the
// position to within 0.01 px. The marker graphs render with S = 4 for this reason
// (docs/experiments.md, "Manipulation over seeds").

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "stages/camera_sim/camera_sim_model.h"
#include "stages/marker/marker_detector.h"

namespace vtp {
namespace {

/// The worst x error of the detected corners, noise-free, over 9 sub-pixel positions
/// of a 30 mm tag 0.48 m in front of the camera (f 600 px: 37.5 px across).
double WorstCornerErrorPx(int supersample) {
  double worst = 0;
  for (int k = 0; k <= 8; ++k) {  // two periods of the S = 2 sawtooth
    CameraSimParams p;
    p.width_px = 640;
    p.height_px = 480;
    p.focal_length_px = 600;
    p.noise_sigma = 0;
    p.supersample = supersample;
    p.marker_dictionary = "DICT_APRILTAG_36h11";
    p.marker_id = 7;
    p.marker_size_m = 0.03;
    p.object.motion = "static";
    p.object.z_m = 0.48;
    p.object.x_m = k / 16.0 * p.object.z_m / p.focal_length_px;  // 0 .. 0.5 px
    for (PatchParams& patch : p.patches) patch.name.clear();
    ValidateParams(p);
    CameraSimModel model(p);
    cv::Mat image;
    CameraTruth truth;
    model.Render(0, model.PosesAt(0), 0, 0, image, truth);
    MarkerDetectorOptions options;
    options.backend = MarkerBackend::kAprilTag;
    MarkerDetector detector(options);
    std::vector<DetectedMarker> found;
    detector.Detect(image, cv::Rect(), found);
    EXPECT_EQ(found.size(), 1u) << "S " << supersample << ", position " << k;
    if (found.size() != 1) continue;
    for (std::size_t c = 0; c < 4; ++c) {
      worst = std::max(worst, std::abs(found[0].corners[c].x - truth.markers[0].corners_px[c].x()));
    }
  }
  return worst;
}

TEST(MarkerEdgePhase, TwoByTwoSamplesHoldAnEdgeOnlyToAQuarterPixel) {
  const double s2 = WorstCornerErrorPx(2), s4 = WorstCornerErrorPx(4);
  std::printf("worst corner error over a pixel's positions: S = 2 %.3f px, S = 4 %.3f px\n", s2,
              s4);
  EXPECT_GT(s2, 0.1);   // measured 0.134 px: the sawtooth of a 1/4 px grid
  EXPECT_LT(s2, 0.15);  // not worse than half the grid
  EXPECT_LT(s4, 0.02);  // measured 0.013 px
}

}  // namespace
}  // namespace vtp
