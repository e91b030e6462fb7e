#pragma once
/// @file
/// MarkerPose: the pose of an object from the fiducial markers on it, per camera frame.
///
/// Pure parts: MarkerDetector (aruco or libapriltag, corner refinement), MarkerTracker
/// (search only a predicted region after a detection, full frame on loss) and
/// MarkerPoseEstimator (IPPE's two solutions, continuity so the pose never flips, joint LM
/// over every marker's corners). The stage reads the intrinsics from `camera_file` or,
/// when that is empty, from each CameraFrame; colour frames are converted to grey.
///
/// Ports: in `frames` (CameraFrame, queue), out `poses` (MarkerPose, one per frame: valid
/// false when no usable marker was seen, the pose fields then hold the last pose).
///
///   marker:
///     kind: MarkerPose
///     params: {dictionary: DICT_APRILTAG_36h11, detector: aruco, marker_size_m: 0.04,
///              marker_ids: "3,4", marker_offsets: "0,0,0,0,0,0; 0.06,0,0,0,0,0",
///              X_WC: "0,0,0,0,0,0", tracking: true}
///
/// Poses in parameters are "x,y,z,roll,pitch,yaw" (metres, radians; R = Rz·Ry·Rx).
/// marker_offsets gives X_OM, each marker's centre and axes in the object frame.

#include <algorithm>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "stages/marker/marker_detector.h"
#include "stages/marker/marker_dictionary.h"
#include "stages/marker/marker_pose_estimator.h"
#include "stages/marker/marker_tracker.h"
#include "stages/vision/camera_frame.h"
#include "stages/vision/vision_types.h"

namespace vtp {

struct MarkerPoseParams {
  std::string detector = "apriltag";
  std::string dictionary = "DICT_APRILTAG_36h11";
  std::string corner_refinement = "edges";
  double subpix_window_cells = 0.3;
  double apriltag_quad_decimate = 2;
  bool apriltag_refine_edges = false;
  bool apriltag_retry_full_resolution = true;
  double small_marker_side_px = 32;
  bool aruco_first = true;
  int apriltag_backoff_searches = 10;
  double marker_size_m = 0.04;
  std::string marker_ids;
  std::string marker_sizes_m;
  std::string marker_offsets;
  std::string object = "object";
  std::string camera_file;
  std::string X_WC;
  bool tracking = true;
  double tracking_margin_sides = 0.5;
  int full_frame_every = 30;
  double max_reprojection_error_px = 2.0;
  double ambiguity_ratio = 3.0;
  bool refine_lm = true;

  template <class V>
  void Visit(V& v) {
    v("detector", detector, "aruco (OpenCV contrib) | apriltag (libapriltag)")
        .OneOf({"aruco", "apriltag"});
    v("dictionary", dictionary,
      "DICT_* predefined dictionary, or a dictionary YAML file (aruco only)")
        .Satisfies("a predefined dictionary when it starts with DICT_",
                   [](const std::string& d) {
                     const std::vector<std::string>& names = PredefinedDictionaryNames();
                     return !d.starts_with("DICT_") ||
                            std::find(names.begin(), names.end(), d) != names.end();
                   })
        .Satisfies(
            "DICT_APRILTAG_*, or a 4x4, 5x5 or 6x6 dictionary, with detector apriltag",
            [this](const std::string& d) { return detector != "apriltag" || AprilTagCanRead(d); });
    v("corner_refinement", corner_refinement,
      "edges (line fit to the sides) | subpix (cornerSubPix, cell-scaled window) | none")
        .OneOf({"edges", "subpix", "none"});
    v("subpix_window_cells", subpix_window_cells, "subpix half-window, in marker cells")
        .Above(0)
        .AtMost(1);
    v("apriltag_quad_decimate", apriltag_quad_decimate, "libapriltag quad_decimate (>= 1)")
        .AtLeast(1);
    v("apriltag_refine_edges", apriltag_refine_edges,
      "libapriltag's own edge refinement (before corner_refinement)");
    v("small_marker_side_px", small_marker_side_px,
      "a full-frame search that finds a marker with a shorter side (px), or misses a listed "
      "one (any, without marker_ids), may have missed others")
        .NonNegative();
    v("aruco_first", aruco_first,
      "detector apriltag: acquire with aruco (fast), libapriltag only when aruco may have "
      "missed a marker");
    v("apriltag_retry_full_resolution", apriltag_retry_full_resolution,
      "detector apriltag: repeat such a search at decimate 1");
    v("apriltag_backoff_searches", apriltag_backoff_searches,
      "aruco_first: after libapriltag found nothing aruco had not, it runs again only on "
      "every N-th full-frame search (or when aruco sees a small marker); 1: every search")
        .AtLeast(1);
    v("marker_size_m", marker_size_m, "side of the black square (all markers by default)")
        .Positive();
    v("marker_ids", marker_ids,
      "ids of the object's markers, comma separated; empty: the lowest id seen");
    v("marker_sizes_m", marker_sizes_m, "per-marker sides, comma separated; empty: marker_size_m");
    v("marker_offsets", marker_offsets,
      "X_OM per marker id, 'x,y,z,roll,pitch,yaw' separated by ';'; empty: identity");
    v("object", object, "object frame name in MarkerPose");
    v("camera_file", camera_file,
      "OpenCV calibration YAML; empty: the intrinsics each CameraFrame carries");
    v("X_WC", X_WC, "camera pose in the world 'x,y,z,roll,pitch,yaw'; empty: no X_WO");
    v("tracking", tracking, "search a predicted region after a detection (full frame on loss)");
    v("tracking_margin_sides", tracking_margin_sides,
      "region margin around the predicted corners, in marker sides")
        .Positive();
    v("full_frame_every", full_frame_every, "tracking: search the full frame every N; 0: on loss")
        .NonNegative();
    v("max_reprojection_error_px", max_reprojection_error_px,
      "reject a pose (or a marker) whose RMS reprojection error is above this")
        .Positive();
    v("ambiguity_ratio", ambiguity_ratio,
      "IPPE solutions within this factor of the best are resolved by continuity")
        .AtLeast(1);
    v("refine_lm", refine_lm, "Levenberg-Marquardt refinement over all corners");
  }
  /// The lists (marker_ids with marker_sizes_m and marker_offsets) and X_WC parse: the
  /// faults ObjectMarkersFromParams and ParsePoseParam would throw.
  void Check(ParamCheck& c) const;
};

/// "x,y,z,roll,pitch,yaw" → pose (R = Rz(yaw)·Ry(pitch)·Rx(roll)). @throws ConfigError.
Eigen::Isometry3d ParsePoseParam(const std::string& text, const std::string& field);
/// The object's markers from the parameters. @throws ConfigError.
std::vector<ObjectMarker> ObjectMarkersFromParams(const MarkerPoseParams& p);
/// How many markers a full-frame search should find: marker_ids' count, 1 without them.
int ExpectedMarkers(const MarkerPoseParams& p);
/// The detector and tracker the stage builds from its parameters (also for benches and
/// the recall tests, so they measure the stage's own path). @throws ConfigError.
MarkerDetectorOptions DetectorOptionsFor(const MarkerPoseParams& p);
MarkerTrackerOptions TrackerOptionsFor(const MarkerPoseParams& p);

class MarkerPoseStage final : public StageOf<MarkerPoseStage> {
 public:
  using Params = MarkerPoseParams;
  static constexpr std::string_view kKind = "MarkerPose";
  static constexpr std::string_view kDoc =
      "object pose from fiducial markers (aruco or libapriltag): IPPE with continuity, "
      "joint LM over several markers, tracking in a predicted region; X_CO and X_WO";

  explicit MarkerPoseStage(const Params& p);
  /// Builds the detector and reads camera_file. @throws ConfigError.
  void Start() override;
  void Process() override;

  /// Frames whose marker was found in the predicted region (no full-frame search).
  std::uint64_t tracked_frames() const { return tracked_frames_; }
  std::uint64_t valid_poses() const { return valid_poses_; }

  InputPort<CameraFrame> frames{*this, "frames"};
  OutputPort<MarkerPose> poses{*this, "poses"};

 private:
  void UseCamera(const CameraModel& camera);

  Params p_;
  std::vector<ObjectMarker> markers_;
  bool has_world_ = false;
  Eigen::Isometry3d X_WC_ = Eigen::Isometry3d::Identity();
  CameraModel file_camera_;
  CameraModel camera_;  ///< the intrinsics the estimator was built for
  std::unique_ptr<MarkerDetector> detector_;
  std::unique_ptr<MarkerTracker> tracker_;
  std::unique_ptr<MarkerPoseEstimator> estimator_;
  Message<CameraFrame> frame_;
  cv::Mat gray_;
  std::vector<DetectedMarker> detections_;
  MarkerPose last_;
  std::uint64_t tracked_frames_ = 0;
  std::uint64_t valid_poses_ = 0;
};

}  // namespace vtp
