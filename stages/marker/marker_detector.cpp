#include "stages/marker/marker_detector.h"

#include <algorithm>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>

#include "pipeline/check.h"
#include "pipeline/config_error.h"
#include "stages/marker/apriltag_family_from_aruco.h"
#include "stages/marker/marker_dictionary.h"

namespace vtp {

struct MarkerDetector::AprilTag {
  apriltag_family_t* family = nullptr;
  void (*destroy_family)(apriltag_family_t*) = nullptr;
  std::unique_ptr<AprilTagFamilyFromAruco> from_aruco;  ///< family of a non-AprilTag dictionary
  apriltag_detector_t* detector = nullptr;

  ~AprilTag() {
    if (detector != nullptr) apriltag_detector_destroy(detector);
    if (family != nullptr && destroy_family != nullptr) destroy_family(family);
  }
};

MarkerDetector::MarkerDetector(const MarkerDetectorOptions& options) : options_(options) {
  dictionary_ = LoadMarkerDictionary(options_.dictionary);
  cells_across_ = dictionary_->markerSize + 2;
  if (options_.aruco_parameters.empty()) {
    options_.aruco_parameters = cv::aruco::DetectorParameters::create();
    options_.aruco_parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
  }
  if (options_.backend != MarkerBackend::kAprilTag) return;
  const std::string family = AprilTagFamilyFor(options_.dictionary);
  Require(options_.apriltag_quad_decimate >= 1, "apriltag_quad_decimate",
          options_.apriltag_quad_decimate, "must be >= 1");
  Require(options_.apriltag_roi_decimate >= 1, "apriltag_roi_decimate",
          options_.apriltag_roi_decimate, "must be >= 1");
  apriltag_ = std::make_unique<AprilTag>();
  int correctable_bits = 2;
  if (family.empty()) {
    apriltag_->from_aruco =
        std::make_unique<AprilTagFamilyFromAruco>(*dictionary_, options_.dictionary);
    apriltag_->family = apriltag_->from_aruco->family();
    correctable_bits = apriltag_->from_aruco->correctable_bits();
  } else if (family == "tag16h5") {
    apriltag_->family = tag16h5_create();
    apriltag_->destroy_family = tag16h5_destroy;
  } else if (family == "tag25h9") {
    apriltag_->family = tag25h9_create();
    apriltag_->destroy_family = tag25h9_destroy;
  } else if (family == "tag36h10") {
    apriltag_->family = tag36h10_create();
    apriltag_->destroy_family = tag36h10_destroy;
  } else {
    apriltag_->family = tag36h11_create();
    apriltag_->destroy_family = tag36h11_destroy;
  }
  apriltag_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(apriltag_->detector, apriltag_->family, correctable_bits);
  apriltag_->detector->quad_decimate = options_.apriltag_quad_decimate;
  apriltag_->detector->quad_sigma = 0;
  apriltag_->detector->nthreads = std::max(1, options_.apriltag_threads);
  apriltag_->detector->refine_edges = options_.apriltag_refine_edges;
  cells_across_ = apriltag_->family->width_at_border;
}

MarkerDetector::~MarkerDetector() = default;

void MarkerDetector::Detect(const cv::Mat& gray, cv::Rect roi, std::vector<DetectedMarker>& out) {
  VTP_CHECK(gray.type() == CV_8UC1);
  const cv::Rect full(0, 0, gray.cols, gray.rows);
  roi = roi.empty() ? full : (roi & full);
  if (roi.width < 8 || roi.height < 8) return;
  const std::size_t first = out.size();
  const cv::Point2f offset(static_cast<float>(roi.x), static_cast<float>(roi.y));
  const cv::Mat view = gray(roi);
  if (options_.backend == MarkerBackend::kAprilTag && roi != full) {
    DetectAprilTag(view, offset, options_.apriltag_roi_decimate, out);
  } else if (options_.backend == MarkerBackend::kAprilTag) {
    AcquireFullFrame(view, out);
  } else {
    DetectAruco(view, offset, out);
  }
  const RefinerCamera* camera = camera_.distortion.empty() ? nullptr : &camera_;
  for (std::size_t i = first; i < out.size(); ++i) {
    RefineMarkerCorners(gray, cells_across_, options_.refinement, camera, out[i].corners);
  }
}

namespace {

double ShortestSidePx(const DetectedMarker& m) {
  double side = 1e9;
  for (std::size_t k = 0; k < 4; ++k) {
    side = std::min<double>(side, cv::norm(m.corners[k] - m.corners[(k + 1) % 4]));
  }
  return side;
}

}  // namespace

bool MarkerDetector::MayHaveMissed(const std::vector<DetectedMarker>& out,
                                   std::size_t first) const {
  double shortest_side_px = 1e9;
  for (std::size_t i = first; i < out.size(); ++i) {
    shortest_side_px = std::min(shortest_side_px, ShortestSidePx(out[i]));
  }
  return static_cast<int>(out.size() - first) < options_.expected_markers ||
         shortest_side_px < options_.small_side_px;
}

void MarkerDetector::AcquireFullFrame(const cv::Mat& image, std::vector<DetectedMarker>& out) {
  const std::size_t first = out.size();
  const cv::Point2f origin(0, 0);
  if (options_.aruco_first) {
    DetectAruco(image, origin, out);
    if (!MayHaveMissed(out, first)) return;
    // aruco saw a marker too small for the decimated image: go to full resolution directly.
    const bool small_seen = std::any_of(
        out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
        [&](const DetectedMarker& m) { return ShortestSidePx(m) < options_.small_side_px; });
    if (last_apriltag_fruitless_ && !small_seen &&
        searches_since_fruitless_ + 1 < options_.apriltag_backoff_searches) {
      ++searches_since_fruitless_;
      ++apriltag_backoffs_;
      return;
    }
    // Keep what aruco found; libapriltag's detections of the same ids replace them.
    aruco_found_.assign(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
    out.resize(first);
  } else {
    aruco_found_.clear();
  }
  ++apriltag_acquisitions_;
  searches_since_fruitless_ = 0;
  const bool small_seen = std::any_of(
      aruco_found_.begin(), aruco_found_.end(),
      [&](const DetectedMarker& m) { return ShortestSidePx(m) < options_.small_side_px; });
  const float decimate =
      small_seen && options_.apriltag_retry_full_resolution ? 1.f : options_.apriltag_quad_decimate;
  DetectAprilTag(image, origin, decimate, out);
  if (options_.apriltag_retry_full_resolution && decimate > 1 && MayHaveMissed(out, first)) {
    out.resize(first);
    ++full_resolution_retries_;
    DetectAprilTag(image, origin, 1, out);
  }
  // Fruitless: libapriltag found no marker that aruco had not found.
  last_apriltag_fruitless_ = std::all_of(
      out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), [&](const DetectedMarker& m) {
        return std::any_of(aruco_found_.begin(), aruco_found_.end(),
                           [&](const DetectedMarker& a) { return a.id == m.id; });
      });
  for (const DetectedMarker& a : aruco_found_) {
    const bool known = std::any_of(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                                   [&](const DetectedMarker& m) { return m.id == a.id; });
    if (!known) out.push_back(a);
  }
}

void MarkerDetector::DetectAruco(const cv::Mat& image, cv::Point2f offset,
                                 std::vector<DetectedMarker>& out) {
  ids_.clear();
  corners_.clear();
  cv::aruco::detectMarkers(image, dictionary_, corners_, ids_, options_.aruco_parameters,
                           rejected_);
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    DetectedMarker m;
    m.id = ids_[i];
    for (std::size_t k = 0; k < 4; ++k) m.corners[k] = corners_[i][k] + offset;
    out.push_back(m);
  }
}

void MarkerDetector::DetectAprilTag(const cv::Mat& image, cv::Point2f offset, float decimate,
                                    std::vector<DetectedMarker>& out) {
  apriltag_->detector->quad_decimate = decimate;
  image_u8_t im{image.cols, image.rows, static_cast<std::int32_t>(image.step[0]),
                const_cast<std::uint8_t*>(image.ptr<std::uint8_t>(0))};
  zarray_t* detections = apriltag_detector_detect(apriltag_->detector, &im);
  // libapriltag puts pixel centres at +0.5 and its corners p[0..3] are, as printed,
  // top-right, top-left, bottom-left, bottom-right (counter-clockwise on screen);
  // OpenCV: centres at integers, clockwise from the top-left.
  const cv::Point2f shift = offset - cv::Point2f(0.5f, 0.5f);
  for (int i = 0; i < zarray_size(detections); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(detections, i, &det);
    DetectedMarker m;
    m.id = det->id;
    for (int k = 0; k < 4; ++k) {
      const int j = (5 - k) % 4;
      m.corners[static_cast<std::size_t>(k)] =
          cv::Point2f(static_cast<float>(det->p[j][0]), static_cast<float>(det->p[j][1])) + shift;
    }
    out.push_back(m);
  }
  apriltag_detections_destroy(detections);
}

}  // namespace vtp
