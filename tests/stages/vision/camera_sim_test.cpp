// CameraSim: rendered markers and patches sit where the truth says; determinism; pooling.
#include "stages/camera_sim/camera_sim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include <Eigen/Eigenvalues>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/camera_sim/camera_sim_model.h"
#include "stages/camera_sim/scene_textures.h"
#include "tests/testing/expect_config_error.h"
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
      EXPECT_LT(CornerRms(corners[0], truth.markers[0]), 0.35)
          << "yaw " << yaw << " pitch " << pitch;
    }
  }
}

// The mismatch (camera_sim_params.h): the frames carry the calibration, the image and the
// truth's pixels come from the other camera; by default the two are the same.
TEST(CameraSimModel, MismatchedCameraRendersThroughOtherIntrinsicsThanItsFramesCarry) {
  CameraSimParams p = MarkerScene();
  p.object.x_m = 0.05;  // off the axis: the principal point's and k1's shifts show
  p.object.y_m = 0.04;
  CameraSimModel exact(p);
  EXPECT_FALSE(p.mismatch.any());
  EXPECT_EQ(exact.true_camera(0).fx, exact.camera(0).fx);
  EXPECT_EQ(exact.true_camera(0).cx, exact.camera(0).cx);
  p.mismatch.focal_error = 0.01;
  p.mismatch.cx_error_px = 2;
  p.mismatch.cy_error_px = -2;
  p.mismatch.k1_error = 0.05;
  ValidateParams(p);
  CameraSimModel model(p);
  EXPECT_DOUBLE_EQ(model.camera(0).fx, 600);  // what the frames carry
  EXPECT_DOUBLE_EQ(model.true_camera(0).fx, 606);
  EXPECT_DOUBLE_EQ(model.true_camera(0).cx, model.camera(0).cx + 2);
  EXPECT_DOUBLE_EQ(model.true_camera(0).cy, model.camera(0).cy - 2);
  EXPECT_DOUBLE_EQ(model.true_camera(0).distortion[0], 0.05);
  cv::Mat image, image_exact;
  CameraTruth truth, truth_exact;
  model.Render(0, model.PosesAt(0), 0, 0, image, truth);
  exact.Render(0, exact.PosesAt(0), 0, 0, image_exact, truth_exact);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  Detect(image, cv::aruco::DICT_APRILTAG_36h11, cv::aruco::CORNER_REFINE_SUBPIX, ids, corners);
  ASSERT_EQ(ids.size(), 1u);
  // The image shows the marker where the truth (the true camera) says...
  EXPECT_LT(CornerRms(corners[0], truth.markers[0]), 0.35);
  // ...which is not where the calibration would put it: the corners moved by px.
  double moved = 0;
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    moved += (truth.markers[0].corners_px[k] - truth_exact.markers[0].corners_px[k]).norm() / 4;
    EXPECT_LT((truth.markers[0].corners_px[k] -
               model.true_camera(0).Project(
                   truth.markers[0].X_CM.ToIsometry() *
                   Eigen::Vector3d((i == 1 || i == 2 ? 0.02 : -0.02), (i <= 1 ? 0.02 : -0.02), 0)))
                  .norm(),
              1e-6)
        << i;
  }
  EXPECT_GT(moved, 2.0);
  // The mismatch's rules name the field.
  CameraSimParams bad = MarkerScene();
  bad.mismatch.focal_error = 0.7;
  EXPECT_CONFIG_ERROR(ValidateParams(bad), "mismatch_focal_error", "0.5");
}

TEST(CameraSimModel, MarkerAboveTheObjectPlaneIsRenderedAndReportedThere) {
  // A tag on a top cap: marker_z_m lifts its plane 50 mm along z_O (toward the camera for
  // this tilted object, so it appears larger and shifted); truth and pixels agree.
  CameraSimParams p = MarkerScene();
  p.object.pitch_rad = 0.3;
  p.marker_size_m = 0.03;
  p.marker_x_m = 0.01;
  p.marker_z_m = 0.05;
  CameraSimModel model(p);
  cv::Mat image;
  CameraTruth truth;
  model.Render(0, model.PosesAt(0), 0, 0, image, truth);
  ASSERT_EQ(truth.marker_count, 1);
  const Eigen::Isometry3d X_CO = truth.X_CO.ToIsometry();
  const Eigen::Vector3d expected = X_CO * Eigen::Vector3d(0.01, 0, 0.05);
  EXPECT_LT((truth.markers[0].X_CM.ToIsometry().translation() - expected).norm(), 1e-12);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  Detect(image, cv::aruco::DICT_APRILTAG_36h11, cv::aruco::CORNER_REFINE_SUBPIX, ids, corners);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_LT(CornerRms(corners[0], truth.markers[0]), 0.35);
  // The same marker on O's own plane lands elsewhere in the image (the offset is real).
  p.marker_z_m = 0;
  CameraTruth flat;
  CameraSimModel(p).Render(0, model.PosesAt(0), 0, 0, image, flat);
  EXPECT_GT((flat.markers[0].corners_px[0] - truth.markers[0].corners_px[0]).norm(), 5.0);
}

/// The crossing of a straight dark/bright edge with row (or column) `line` of the image,
/// from area integration alone: the dark fraction summed over a window across the edge
/// is the dark length inside the window, exact for a straight edge rendered by area
/// integration (up to the 1/S² subsample quantization).
double EdgeCrossing(const cv::Mat& image, bool along_row, int line, double guess, bool dark_first) {
  const int x0 = static_cast<int>(std::floor(guess)) - 3, x1 = x0 + 7;
  double dark = 0;
  for (int x = x0; x <= x1; ++x) {
    const float v = along_row ? image.at<float>(line, x) : image.at<float>(x, line);
    dark += (kMarkerWhite - v) / (kMarkerWhite - kMarkerBlack);
  }
  return dark_first ? x0 - 0.5 + dark : x1 + 0.5 - dark;
}

TEST(SceneRenderer, MarkerEdgesFitTheTruthCornersToHundredthsOfAPixel) {
  for (const int supersample : {4, 8})
    for (const double yaw : {0.0, 0.25, -0.4}) {
      CameraSimParams p = MarkerScene();
      p.object.x_m = 0.011;
      p.object.y_m = 0.007;
      p.object.yaw_rad = yaw;
      p.object.pitch_rad = 0.3;
      CameraSimModel model(p);
      CameraTruth truth;
      model.Truth(0, model.PosesAt(0), 0, 0, truth);
      // Render the marker alone, before noise and 8-bit rounding.
      std::vector<ScenePlane> planes(1);
      cv::aruco::PREDEFINED_DICTIONARY_NAME dict = cv::aruco::DICT_APRILTAG_36h11;
      planes[0].texture = MarkerTexture(dict, 0, 2);
      planes[0].width_m = planes[0].height_m = 0.04 * planes[0].texture.cols / MarkerCells(dict);
      planes[0].nearest = true;
      const Eigen::Isometry3d X_CM = truth.markers[0].X_CM.ToIsometry();
      SceneRenderer renderer(model.camera(0), supersample, 100);
      cv::Mat image;
      renderer.Render(planes, std::span<const Eigen::Isometry3d>(&X_CM, 1), image);

      const auto& c = truth.markers[0].corners_px;
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& q : c) centre += q / 4;
      // Each side: sample crossings along its middle 60 %, fit a line a·s + b.
      Eigen::Vector3d lines[4];
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d a = c[static_cast<std::size_t>(k)],
                              b = c[static_cast<std::size_t>((k + 1) % 4)];
        const bool steep =
            std::abs(b.y() - a.y()) > std::abs(b.x() - a.x());  // crossings along rows
        std::vector<Eigen::Vector2d> points;
        const double s0 = steep ? std::min(a.y(), b.y()) : std::min(a.x(), b.x());
        const double s1 = steep ? std::max(a.y(), b.y()) : std::max(a.x(), b.x());
        for (int line = static_cast<int>(std::ceil(s0 + 0.2 * (s1 - s0)));
             line <= static_cast<int>(std::floor(s0 + 0.8 * (s1 - s0))); ++line) {
          const double t =
              (line - (steep ? a.y() : a.x())) / ((steep ? b.y() - a.y() : b.x() - a.x()));
          const Eigen::Vector2d on = a + t * (b - a);
          const double guess = steep ? on.x() : on.y();
          const bool dark_first = steep ? centre.x() < guess : centre.y() < guess;
          const double crossing = EdgeCrossing(image, steep, line, guess, dark_first);
          points.push_back(steep ? Eigen::Vector2d(crossing, line)
                                 : Eigen::Vector2d(line, crossing));
        }
        ASSERT_GE(points.size(), 10u);
        // Total least squares line n·x = d.
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (const auto& q : points) mean += q / static_cast<double>(points.size());
        Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
        for (const auto& q : points) scatter += (q - mean) * (q - mean).transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
        const Eigen::Vector2d n = eig.eigenvectors().col(0);
        lines[k] = Eigen::Vector3d(n.x(), n.y(), -n.dot(mean));
      }
      for (int k = 0; k < 4; ++k) {
        // Corner k is where side k-1 (from corner k-1 to k) meets side k.
        const Eigen::Vector3d x = lines[(k + 3) % 4].cross(lines[k]);
        const Eigen::Vector2d corner = x.head<2>() / x.z();
        // The quantization of coverage to 1/S² leaves ~0.25/S px after the line fit.
        EXPECT_LT((corner - c[static_cast<std::size_t>(k)]).norm(), 0.25 / supersample)
            << "S " << supersample << " yaw " << yaw << " corner " << k << ": "
            << corner.transpose() << " vs " << c[static_cast<std::size_t>(k)].transpose();
      }
    }
}

TEST(CameraSimModel, SameSeedSameFramesOtherSeedOtherNoise) {
  CameraSimParams p;
  p.object.motion = "circular";
  p.blur_sigma_px = 0.8;
  p.gain_amplitude = 0.2;
  CameraSimModel a(p), b(p);
  p.seed = 2;
  CameraSimModel c(p);
  cv::Mat ia, ib, ic;
  CameraTruth ta, tb, tc;
  for (int i : {0, 7, 3}) {  // any frame alone, in any order
    const double t = i / 30.0;
    a.Render(0, a.PosesAt(t), t, i, ia, ta);
    b.Render(0, b.PosesAt(t), t, i, ib, tb);
    c.Render(0, c.PosesAt(t), t, i, ic, tc);
    EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0) << i;
    EXPECT_GT(cv::norm(ia, ic, cv::NORM_L1), 0) << i;
    EXPECT_EQ(ta.markers[0].corners_px[0], tb.markers[0].corners_px[0]);
    EXPECT_EQ(ta.markers[0].corners_px[0], tc.markers[0].corners_px[0]);  // truth: no noise
  }
}

TEST(CameraSimModel, DistortedCameraRendersCornersWhereTheDistortedProjectionSays) {
  CameraSimParams p = MarkerScene();
  p.k1 = 0.0995485;
  p.k2 = -0.206384;
  p.p1 = 0.00754589;
  p.p2 = 0.00336531;
  p.object.x_m = 0.12;  // off-centre, where distortion moves corners by pixels
  p.object.y_m = 0.08;
  CameraSimModel model(p);
  cv::Mat image;
  CameraTruth truth;
  model.Render(0, model.PosesAt(0), 0, 0, image, truth);
  // Undistorted pinhole corners differ from the truth by more than a pixel ...
  CameraModel pinhole = model.camera(0);
  pinhole.distortion = {};
  const Eigen::Vector3d top_left_M(-0.02, 0.02, 0);
  const Eigen::Vector2d undistorted =
      pinhole.Project(truth.markers[0].X_CM.ToIsometry() * top_left_M);
  EXPECT_GT((undistorted - truth.markers[0].corners_px[0]).norm(), 1.0);
  // ... and the detector finds the distorted ones.
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  Detect(image, cv::aruco::DICT_APRILTAG_36h11, cv::aruco::CORNER_REFINE_SUBPIX, ids, corners);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_LT(CornerRms(corners[0], truth.markers[0]), 0.3);
}

TEST(CameraSimModel, PatchTruthHomographyMapsFrameZeroCornersToTodaysCorners) {
  CameraSimParams p;
  p.object.motion = "linear";
  p.object.velocity_z_m_s = 0.1;
  p.object.yaw_rate_rad_s = 0.5;
  p.object.pitch_rate_rad_s = 0.3;
  CameraSimModel model(p);
  CameraTruth t0, t1;
  model.Truth(0, model.PosesAt(0), 0, 0, t0);
  model.Truth(0, model.PosesAt(0.6), 0.6, 18, t1);
  ASSERT_EQ(t1.patch_count, 1);
  EXPECT_EQ(t1.patches[0].name.view(), "object_end");
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d x0 = t0.patches[0].corners_px[static_cast<std::size_t>(k)];
    const Eigen::Vector3d h = t1.patches[0].H_from_first * Eigen::Vector3d(x0.x(), x0.y(), 1);
    EXPECT_LT((h.head<2>() / h.z() - t1.patches[0].corners_px[static_cast<std::size_t>(k)]).norm(),
              1e-6);
  }
  const Eigen::Vector2d c0 = t0.patches[0].center_px;
  const Eigen::Vector2d affine_centre =
      t1.patches[0].affine_from_first * Eigen::Vector3d(c0.x(), c0.y(), 1);
  EXPECT_LT((affine_centre - t1.patches[0].center_px).norm(), 1e-6);
}

TEST(CameraSimParams, ValidateNamesTheField) {
  CameraSimParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.marker_dictionary = "DICT_9X9_1";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "marker_dictionary",
                      "marker_dictionary = \"DICT_9X9_1\": must be one of: ");
  p = CameraSimParams();
  p.marker_dictionary = "DICT_4X4_50";
  p.marker_id = 50;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "marker_id",
                      "marker_id = 50: must be an id of DICT_4X4_50 (0..49)");
  p = CameraSimParams();
  p.marker_2.id = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "marker_2_id",
                      "marker_2_id = 0: must be different from marker_id");
  p.marker_2.id = 1000;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "marker_2_id", "must be an id of DICT_APRILTAG_36h11");
  p.marker_2.id = 1;
  p.marker_2.size_m = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "marker_2_size_m",
                      "marker_2_size_m = 0: must be finite and in (0, 10) m");
  p.marker_2.size_m = 0.04;
  p.marker_2.yaw_rad = std::nan("");
  EXPECT_CONFIG_ERROR(ValidateParams(p), "marker_2_yaw_rad", "must be finite while marker_2_id");
  p.marker_2.id = -1;  // off: its other fields are not checked
  p.marker_2.size_m = 0;
  EXPECT_NO_THROW(ValidateParams(p));
  p = CameraSimParams();
  p.object.motion = "spiral";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "object_motion",
                      "must be one of: static, linear, circular, sinusoidal");
  p = CameraSimParams();
  p.object.velocity_y_m_s = std::numeric_limits<double>::infinity();
  EXPECT_CONFIG_ERROR(ValidateParams(p), "object_velocity_y_m_s",
                      "object_velocity_y_m_s = inf: must be finite");
  p = CameraSimParams();
  p.object.motion = "sinusoidal";
  p.object.period_s = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "object_period_s",
                      "must be > 0 s for a circular or sinusoidal motion");
  p.object.motion = "linear";  // the period is unused
  EXPECT_NO_THROW(ValidateParams(p));
  p.object.motion = "circular";
  p.object.period_s = 1;
  p.object.radius_m = -0.01;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "object_radius_m", "must be >= 0 m for a circular motion");
  p = CameraSimParams();
  p.patches[1].name = "left_tip";
  p.patches[1].attach = "gripper";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patch_2_attach", "must be one of: object, camera");
  p.patches[1].attach = "camera";
  p.patches[1].texture = "dots";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patch_2_texture", "must be one of: random, checker");
  p.patches[1].texture = "checker";
  p.patches[1].texels = 1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patch_2_texels",
                      "patch_2_texels = 1: must be in [2, 1024]");
  p.patches[1].texels = 8;
  p.patches[1].size_m = 10;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patch_2_size_m", "must be finite and in (0, 10) m");
  p.patches[1].size_m = 0.02;
  p.patches[1].trajectory.period_s = std::nan("");
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patch_2_period_s", "must be finite");
  p.patches[1].name.clear();  // no patch: its other fields are not checked
  p.patches[1].size_m = 0;
  EXPECT_NO_THROW(ValidateParams(p));
  p = CameraSimParams();
  p.patches[1].name = "object_end";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patch_2_name", "must differ from patch_1_name");
  p.patches[1].name = std::string(32, 'n');
  EXPECT_CONFIG_ERROR(ValidateParams(p), "patch_2_name", "must be at most 31 characters");
  p = CameraSimParams();
  p.stereo = true;
  p.stereo_baseline_m = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "stereo_baseline_m", "must be nonzero");
  p.stereo = false;  // the baseline is unused
  EXPECT_NO_THROW(ValidateParams(p));
  p = CameraSimParams();
  p.stereo_vergence_rad = 2;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "stereo_vergence_rad",
                      "stereo_vergence_rad = 2: must be in (-pi/2, pi/2) rad");
  p = CameraSimParams();
  p.cx_px = 640;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "cx_px", "must be -1 (centre) or inside the image");
  p = CameraSimParams();
  p.cy_px = -0.5;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "cy_px", "must be -1 (centre) or inside the image");
  p = CameraSimParams();
  p.k2 = -10;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "k2", "k2 = -10: must be finite and > -10");
  p = CameraSimParams();
  p.gain_amplitude = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "gain_amplitude",
                      "must be smaller than gain in magnitude (gain(t) stays > 0)");
  p = CameraSimParams();
  p.width_px = 15;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "width_px", "width_px = 15: must be in [16, 8192] px");
  p = CameraSimParams();
  p.rate_hz = 10001;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rate_hz",
                      "rate_hz = 10001: must be finite and <= 10000 Hz");
  p = CameraSimParams();
  p.camera_name = std::string(25, 'c');
  EXPECT_CONFIG_ERROR(ValidateParams(p), "camera_name", "must be at most 24 characters");
  p = CameraSimParams();
  p.marker_size_m = 10;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "marker_size_m",
                      "marker_size_m = 10: must be finite and < 10 m");
  p = CameraSimParams();
  p.noise_sigma = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "noise_sigma", "noise_sigma = -1: must be in [0, 100]");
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

TEST(CameraSim, WarmSourceReusesItsPoolAndDropsWhenItIsHeld) {
  CameraSimParams p;
  p.pool_slots = 4;
  p.width_px = 160;
  p.height_px = 120;
  p.focal_length_px = 150;
  CameraSim sim(p);
  testing::StageHarness h(sim, 8);
  h.Watch<CameraFrame>("frames");
  std::set<const std::uint8_t*> buffers;
  for (int i = 0; i < 40; ++i) {
    h.SetTimeNs(i * sim.period_ns());
    h.Process();
    for (const auto& m : h.Drain<CameraFrame>("frames")) buffers.insert(m.payload.image.data());
  }
  // Consumed promptly: two slots alternate (one in the ring, one drained), never more.
  EXPECT_LE(buffers.size(), 4u);
  EXPECT_LE(sim.pool(0).stats().high_water, 2);
  EXPECT_EQ(sim.pool(0).stats().acquired, 40u);
  // A consumer that holds frames exhausts the pool: frames are dropped and counted.
  std::vector<Message<CameraFrame>> held;
  for (int i = 40; i < 50; ++i) {
    h.SetTimeNs(i * sim.period_ns());
    h.Process();
    for (auto& m : h.Drain<CameraFrame>("frames")) held.push_back(m);
  }
  EXPECT_EQ(held.size(), 4u);
  EXPECT_EQ(sim.dropped_frames(), 6u);
  EXPECT_EQ(sim.pool(0).stats().exhausted, 6u);
}

}  // namespace
}  // namespace vtp
