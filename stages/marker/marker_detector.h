#pragma once
/// @file
/// Finds fiducial markers in an 8-bit grey image, optionally only inside a region of
/// interest, with OpenCV 4.6 contrib aruco (any dictionary, predefined or from a file)
/// or libapriltag (the DICT_APRILTAG_* families, and any 4x4, 5x5 or 6x6 aruco dictionary
/// through apriltag_family_from_aruco.h), then refines the corners
/// (marker_corner_refiner.h). Corners come out in full-image coordinates, OpenCV's
/// corner order and pixel convention whatever the backend: libapriltag puts pixel
/// centres at +0.5 and orders corners from the bottom-left, both corrected here.

#include <array>
#include <cstdint>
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
  /// DICT_* name or a dictionary YAML file; apriltag: DICT_APRILTAG_* or a 4x4..6x6 one.
  std::string dictionary = "DICT_APRILTAG_36h11";
  CornerRefinerOptions refinement;
  float apriltag_quad_decimate = 2;  ///< libapriltag's quad_decimate, full-frame search
  /// quad_decimate inside a region of interest (the tracker's small patches).
  float apriltag_roi_decimate = 1;
  /// A full-frame search may have missed a marker when it finds fewer than
  /// `expected_markers`, or one with a side shorter than `small_side_px` (smaller ones
  /// may be out of its reach). 0: neither rule.
  int expected_markers = 0;
  double small_side_px = 0;
  /// apriltag: repeat such a search at quad_decimate 1 (when quad_decimate > 1); after
  /// aruco found a marker under small_side_px, search at decimate 1 directly.
  bool apriltag_retry_full_resolution = false;
  /// apriltag, full frame: search with aruco first (several times faster) and run
  /// libapriltag only when aruco may have missed a marker.
  bool aruco_first = false;
  /// aruco_first: after a libapriltag full-frame search that found nothing aruco had not
  /// (the markers are out of sight, not too small for aruco), the next N - 1 full-frame
  /// searches are aruco alone; libapriltag runs again on the N-th, or at once when aruco
  /// may have missed a marker it saw (one under small_side_px). 1: libapriltag whenever
  /// aruco may have missed one. Bounds the cost while a listed marker stays hidden.
  int apriltag_backoff_searches = 1;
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
  /// libapriltag decodes DICT_APRILTAG_* with its own families, other dictionaries
  /// (4x4, 5x5, 6x6 bits) with a family made from the dictionary.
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
  /// Full-frame searches repeated at decimate 1, since construction.
  std::uint64_t full_resolution_retries() const { return full_resolution_retries_; }
  /// Full-frame searches that ran libapriltag (all of them unless aruco_first).
  std::uint64_t apriltag_acquisitions() const { return apriltag_acquisitions_; }
  /// Full-frame searches left to aruco by apriltag_backoff_searches, since construction.
  std::uint64_t apriltag_backoffs() const { return apriltag_backoffs_; }
  const MarkerDetectorOptions& options() const { return options_; }

 private:
  /// The full-frame search of the apriltag backend (aruco first, decimate, retry).
  void AcquireFullFrame(const cv::Mat& image, std::vector<DetectedMarker>& out);
  /// By the retry rules, the detections out[first..] may lack a marker.
  bool MayHaveMissed(const std::vector<DetectedMarker>& out, std::size_t first) const;
  void DetectAruco(const cv::Mat& image, cv::Point2f offset, std::vector<DetectedMarker>& out);
  void DetectAprilTag(const cv::Mat& image, cv::Point2f offset, float decimate,
                      std::vector<DetectedMarker>& out);

  MarkerDetectorOptions options_;
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  int cells_across_ = 0;
  RefinerCamera camera_;
  struct AprilTag;
  std::unique_ptr<AprilTag> apriltag_;
  std::uint64_t full_resolution_retries_ = 0;
  std::uint64_t apriltag_acquisitions_ = 0;
  std::uint64_t apriltag_backoffs_ = 0;
  int searches_since_fruitless_ = 0;  ///< aruco-only searches since a fruitless libapriltag one
  bool last_apriltag_fruitless_ = false;
  std::vector<DetectedMarker> aruco_found_;
  std::vector<int> ids_;
  std::vector<std::vector<cv::Point2f>> corners_, rejected_;
};

}  // namespace vtp
