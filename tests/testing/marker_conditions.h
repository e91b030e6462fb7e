#pragma once
/// @file
/// The marker detection test set the tests and vision_bench share: CameraSim sequences
/// under what real cameras add (optical and motion blur, sensor noise, JPEG, vignetting and
/// a lighting gradient, small tags, strong perspective, a gripper finger), each frame with
/// CameraSim's exact corners and pose, and OpenCV's tutorial photographs with the gold
/// corners of OpenCV's own test. Score() runs one detection method over a set and counts a
/// marker found when its id matches and all four corners lie within 3 px of the truth.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "stages/vision/camera_model.h"

namespace vtp::testing {

inline constexpr double kFoundWithinPx = 3.0;

struct TruthMarker {
  int id = 0;
  std::array<cv::Point2f, 4> corners{};  ///< OpenCV order and pixel convention
  bool has_pose = false;                 ///< rendered: X_CM and size_m are exact
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  double size_m = 0;
};

struct LabelledFrame {
  cv::Mat gray;
  std::vector<TruthMarker> markers;  ///< every marker fully in the image
};

struct MarkerTestSet {
  std::string name;
  std::string dictionary;
  CameraModel camera;
  std::vector<LabelledFrame> frames;  ///< a continuous sequence (rendered) or photographs
};

/// The rendered conditions, `frames` each, at width x height with focal length f_px
/// (tags keep their 12–30 px in "small_tags" whatever f_px).
std::vector<std::string> RenderedConditionNames();
MarkerTestSet RenderCondition(const std::string& name, int width, int height, double f_px,
                              int frames);
/// The tutorial photographs under `dir` (expected_corners.csv), one set each; empty when
/// the folder is absent.
std::vector<MarkerTestSet> PhotoSets(const std::string& dir);
/// Tag-free clutter: rectangles, checkerboards, lines, text, blobs, noise and blur.
cv::Mat ClutterFrame(int width, int height, int seed);

enum class MarkerMethod {
  kAprilTagD1,   ///< libapriltag, quad_decimate 1, its refine_edges
  kAprilTagD2,   ///< the same at quad_decimate 2
  kOpenCvAruco,  ///< cv::aruco::detectMarkers with default parameters
  kVtpAruco,     ///< vtpipe's former default: aruco, edge refinement, tracking
  kVtpDefault,   ///< vtpipe's default MarkerPose path (DetectorOptionsFor defaults, tracking)
};
inline constexpr std::array<MarkerMethod, 5> kAllMethods{
    MarkerMethod::kAprilTagD1, MarkerMethod::kAprilTagD2, MarkerMethod::kOpenCvAruco,
    MarkerMethod::kVtpAruco, MarkerMethod::kVtpDefault};
const char* MethodName(MarkerMethod method);

struct MethodScore {
  int markers = 0;  ///< truth markers over all frames
  int found = 0;    ///< of them, detected with all corners within kFoundWithinPx
  int wrong = 0;    ///< detections matching no truth marker (false or misplaced)
  double median_translation_error_m = 0;  ///< IPPE pose of found, rendered markers; 0: none
  double cpu_ms_per_frame = 0;  ///< detection's thread CPU time (for vision_bench; never asserted)
  double recall() const { return markers > 0 ? static_cast<double>(found) / markers : 0; }
};
MethodScore Score(const MarkerTestSet& set, MarkerMethod method);

}  // namespace vtp::testing
