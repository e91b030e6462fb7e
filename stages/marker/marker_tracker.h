#pragma once
/// @file
/// Tracking mode of the marker detector: after a frame with markers, the next frame is
/// searched only in a region of interest around each marker's predicted corners (last
/// corners + last velocity, grown by a margin of `margin_sides` × the marker's side plus
/// the velocity), so detection costs a few small patches instead of the whole image. When
/// a tracked marker is not found in its region (occlusion, a jump, leaving the image)
/// the same frame is searched in full, so no frame is lost to the prediction.
/// `full_frame_every` > 0 also searches in full every N frames to pick up new markers.

#include <vector>

#include <opencv2/core.hpp>

#include "stages/marker/marker_detector.h"

namespace vtp {

struct MarkerTrackerOptions {
  bool enabled = true;
  double margin_sides = 0.5;  ///< ROI margin around the predicted corners, in marker sides
  int min_margin_px = 8;
  int full_frame_every = 0;  ///< 0: only on loss
};

class MarkerTracker {
 public:
  MarkerTracker(MarkerDetector& detector, const MarkerTrackerOptions& options)
      : detector_(detector), options_(options) {}

  /// Detections of `gray` into `out` (cleared first).
  void Detect(const cv::Mat& gray, std::vector<DetectedMarker>& out);

  /// The last Detect found everything in predicted regions (no full-frame search).
  bool tracked() const { return tracked_; }
  /// The regions searched by the last tracked Detect.
  const std::vector<cv::Rect>& regions() const { return regions_; }
  void Reset() { tracks_.clear(); }

 private:
  struct Track {
    DetectedMarker last;
    cv::Point2f velocity_px{0, 0};  ///< centre motion per frame
  };
  void PredictRegions(const cv::Size& size);
  void Update(const std::vector<DetectedMarker>& found);

  MarkerDetector& detector_;
  MarkerTrackerOptions options_;
  std::vector<Track> tracks_, next_;
  std::vector<cv::Rect> regions_;
  bool tracked_ = false;
  int frames_since_full_ = 0;
};

}  // namespace vtp
