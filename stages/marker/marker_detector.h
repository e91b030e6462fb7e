#pragma once
/// @file
/// Finds fiducial markers in an 8-bit grey image, optionally only inside a region of
/// interest, with OpenCV 4.6 contrib aruco (any dictionary, predefined or from a file)
/// or libapriltag (the DICT_APRILTAG_* families), then refines the corners
/// (marker_corner_refiner.h). Corners come out in full-image coordinates, OpenCV's
/// corner order and pixel convention whatever the backend: libapriltag puts pixel
/// centres at +0.5 and orders corners from the bottom-left, both corrected here.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "stages/marker/marker_corner_refiner.h"

namespace vtp {

enum class MarkerBackend { kAruco, kAprilTag };

struct MarkerDetectorOptions {
  MarkerBackend backend = MarkerBackend::kAruco;
  /// DICT_* name or a dictionary YAML file (aruco); DICT_APRILTAG_* (apriltag).
  std::string dictionary = "DICT_APRILTAG_36h11";
  CornerRefinerOptions refinement;
  float apriltag_quad_decimate = 2;  ///< libapriltag's quad_decimate
  int apriltag_threads = 1;
  bool apriltag_refine_edges = true;
  /// aruco: the detector parameters (default: OpenCV's, corner refinement off).
  cv::Ptr<cv::aruco::DetectorParameters> aruco_parameters;
};

/// One detection: the id and the four corners (top-left, top-right, bottom-right,
/// bottom-left of the marker as printed), pixels.
struct DetectedMarker {
  int id = 0;
  std::array<cv::Point2f, 4> corners{};
};

class MarkerDetector {
 public:
  /// Throws ConfigError for an unknown dictionary or one the backend cannot decode.
  explicit MarkerDetector(const MarkerDetectorOptions& options);
  ~MarkerDetector();
  MarkerDetector(const MarkerDetector&) = delete;
  MarkerDetector& operator=(const MarkerDetector&) = delete;

  /// Lens distortion for the edge refinement (sides are straight only once undistorted).
  void SetCamera(const RefinerCamera& camera) { camera_ = camera; }

  /// Appends the markers found in `gray` (CV_8UC1) inside `roi` (clipped to the image;
  /// an empty rect means the whole image) to `out`.
  void Detect(const cv::Mat& gray, cv::Rect roi, std::vector<DetectedMarker>& out);

  /// The marker's width in cells, black border included.
  int cells_across() const { return cells_across_; }
  const MarkerDetectorOptions& options() const { return options_; }

 private:
  void DetectAruco(const cv::Mat& image, cv::Point2f offset, std::vector<DetectedMarker>& out);
  void DetectAprilTag(const cv::Mat& image, cv::Point2f offset, std::vector<DetectedMarker>& out);

  MarkerDetectorOptions options_;
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  int cells_across_ = 0;
  RefinerCamera camera_;
  struct AprilTag;
  std::unique_ptr<AprilTag> apriltag_;
  std::vector<int> ids_;
  std::vector<std::vector<cv::Point2f>> corners_, rejected_;
};

}  // namespace vtp
