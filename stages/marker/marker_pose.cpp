#include "stages/marker/marker_pose.h"

#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "pipeline/config_error.h"
#include "stages/marker/marker_dictionary.h"

namespace vtp {

namespace {

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, separator)) {
    const auto first = item.find_first_not_of(" \t");
    const auto last = item.find_last_not_of(" \t");
    out.push_back(first == std::string::npos ? "" : item.substr(first, last - first + 1));
  }
  return out;
}

double ParseNumber(const std::string& text, const std::string& field, const std::string& whole) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  Require(used == text.size() && !text.empty() && std::isfinite(value), field, "'" + whole + "'",
          "'" + text + "' is not a number");
  return value;
}

CornerRefinement ParseRefinement(const std::string& name) {
  if (name == "edges") return CornerRefinement::kEdges;
  if (name == "subpix") return CornerRefinement::kSubpix;
  if (name == "none") return CornerRefinement::kNone;
  Require(false, "corner_refinement", name, "must be edges, subpix or none");
  return CornerRefinement::kNone;
}

bool SameIntrinsics(const CameraModel& a, const CameraModel& b) {
  return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.skew == b.skew &&
         a.distortion == b.distortion;
}

}  // namespace

Eigen::Isometry3d ParsePoseParam(const std::string& text, const std::string& field) {
  const std::vector<std::string> parts = Split(text, ',');
  Require(parts.size() == 6, field, "'" + text + "'",
          "expected 6 numbers x,y,z,roll,pitch,yaw (metres, radians)");
  double v[6];
  for (std::size_t i = 0; i < 6; ++i) v[i] = ParseNumber(parts[i], field, text);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return X;
}

std::vector<ObjectMarker> ObjectMarkersFromParams(const MarkerPoseParams& p) {
  std::vector<ObjectMarker> markers;
  if (p.marker_ids.empty()) {
    Require(p.marker_offsets.empty() && p.marker_sizes_m.empty(), "marker_ids", "''",
            "marker_offsets and marker_sizes_m need marker_ids");
    return markers;
  }
  const std::vector<std::string> ids = Split(p.marker_ids, ',');
  const std::vector<std::string> sizes =
      p.marker_sizes_m.empty() ? std::vector<std::string>{} : Split(p.marker_sizes_m, ',');
  const std::vector<std::string> offsets =
      p.marker_offsets.empty() ? std::vector<std::string>{} : Split(p.marker_offsets, ';');
  Require(ids.size() <= static_cast<std::size_t>(MarkerPose::kMaxMarkers), "marker_ids",
          p.marker_ids, "at most " + std::to_string(MarkerPose::kMaxMarkers) + " markers");
  Require(sizes.empty() || sizes.size() == ids.size(), "marker_sizes_m", p.marker_sizes_m,
          "needs one size per marker id (" + std::to_string(ids.size()) + ")");
  Require(offsets.empty() || offsets.size() == ids.size(), "marker_offsets", p.marker_offsets,
          "needs one pose per marker id (" + std::to_string(ids.size()) + "), ';' separated");
  for (std::size_t i = 0; i < ids.size(); ++i) {
    ObjectMarker m;
    const double id = ParseNumber(ids[i], "marker_ids", p.marker_ids);
    Require(id >= 0 && id == std::floor(id), "marker_ids", p.marker_ids,
            "ids are non-negative integers");
    m.id = static_cast<int>(id);
    for (const ObjectMarker& other : markers) {
      Require(other.id != m.id, "marker_ids", p.marker_ids, "lists an id twice");
    }
    m.size_m =
        sizes.empty() ? p.marker_size_m : ParseNumber(sizes[i], "marker_sizes_m", p.marker_sizes_m);
    Require(m.size_m > 0, "marker_sizes_m", p.marker_sizes_m, "sizes must be > 0");
    if (!offsets.empty()) m.X_OM = ParsePoseParam(offsets[i], "marker_offsets");
    markers.push_back(m);
  }
  return markers;
}

void MarkerPoseParams::Check(ParamCheck& c) const {
  c.Parses([this] { ObjectMarkersFromParams(*this); });
  if (!X_WC.empty()) c.Parses([this] { ParsePoseParam(X_WC, "X_WC"); });
}

MarkerPoseStage::MarkerPoseStage(const Params& p) : p_(p) {
  markers_ = ObjectMarkersFromParams(p_);
  has_world_ = !p_.X_WC.empty();
  if (has_world_) X_WC_ = ParsePoseParam(p_.X_WC, "X_WC");
  last_.object.assign(p_.object);
}

int ExpectedMarkers(const MarkerPoseParams& p) {
  return std::max(1, static_cast<int>(ObjectMarkersFromParams(p).size()));
}

MarkerDetectorOptions DetectorOptionsFor(const MarkerPoseParams& p) {
  MarkerDetectorOptions options;
  options.backend = p.detector == "apriltag" ? MarkerBackend::kAprilTag : MarkerBackend::kAruco;
  options.dictionary = p.dictionary;
  options.refinement.method = ParseRefinement(p.corner_refinement);
  options.refinement.subpix_window_cells = p.subpix_window_cells;
  options.apriltag_quad_decimate = static_cast<float>(p.apriltag_quad_decimate);
  options.apriltag_refine_edges = p.apriltag_refine_edges;
  options.expected_markers = ExpectedMarkers(p);
  options.small_side_px = p.small_marker_side_px;
  options.apriltag_retry_full_resolution = p.apriltag_retry_full_resolution;
  options.aruco_first = p.aruco_first;
  options.apriltag_backoff_searches = p.apriltag_backoff_searches;
  return options;
}

MarkerTrackerOptions TrackerOptionsFor(const MarkerPoseParams& p) {
  MarkerTrackerOptions tracking;
  tracking.enabled = p.tracking;
  tracking.margin_sides = p.tracking_margin_sides;
  tracking.full_frame_every = p.full_frame_every;
  return tracking;
}

void MarkerPoseStage::Start() {
  if (!p_.camera_file.empty()) file_camera_ = LoadCameraModel(p_.camera_file);
  detector_ = std::make_unique<MarkerDetector>(DetectorOptionsFor(p_));
  tracker_ = std::make_unique<MarkerTracker>(*detector_, TrackerOptionsFor(p_));
  if (file_camera_.valid()) UseCamera(file_camera_);
}

void MarkerPoseStage::UseCamera(const CameraModel& camera) {
  camera_ = camera;
  MarkerPoseEstimatorOptions options;
  options.max_reprojection_error_px = p_.max_reprojection_error_px;
  options.ambiguity_ratio = p_.ambiguity_ratio;
  options.refine_lm = p_.refine_lm;
  estimator_ = std::make_unique<MarkerPoseEstimator>(
      camera.CameraMatrix(), camera.DistortionCoefficients(), markers_, p_.marker_size_m, options);
  RefinerCamera refiner;
  refiner.camera_matrix = cv::Matx33d(camera.CameraMatrix());
  if (camera.has_distortion()) refiner.distortion = camera.DistortionCoefficients();
  detector_->SetCamera(refiner);
}

void MarkerPoseStage::Process() {
  if (!frames.Read(frame_)) return;
  const CameraFrame& f = frame_.payload;
  const cv::Mat view = f.image.View();
  const CameraModel& camera = file_camera_.valid() ? file_camera_ : f.intrinsics;
  if (view.empty() || (view.channels() != 1 && view.channels() != 3) || !camera.valid()) {
    CountBadInput();  // no pixels, an odd format, or no intrinsics to measure with
    return;
  }
  if (estimator_ == nullptr || !SameIntrinsics(camera, camera_)) UseCamera(camera);
  const cv::Mat* gray = &view;
  if (view.channels() == 3) {
    cv::cvtColor(view, gray_, cv::COLOR_BGR2GRAY);
    gray = &gray_;
  }
  tracker_->Detect(*gray, detections_);
  MarkerPose out = last_;
  out.camera_id = f.camera_id;
  out.tracking = tracker_->tracked();
  if (estimator_->Estimate(detections_, out)) {
    ++valid_poses_;
    if (out.tracking) ++tracked_frames_;
    out.has_world = has_world_;
    if (has_world_) out.X_WO = Pose3::FromIsometry(X_WC_ * out.X_CO.ToIsometry());
    last_ = out;
  } else {
    out.valid = false;
    out.marker_count = 0;
  }
  poses.Emit(out, frame_.origin_ns);
}

}  // namespace vtp
