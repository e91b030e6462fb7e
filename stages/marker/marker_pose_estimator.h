#pragma once
/// @file
/// The pose of an object from the markers seen on it, in one camera frame.
///
/// Each marker: cv::solvePnPGeneric(SOLVEPNP_IPPE_SQUARE) gives the two planar
/// solutions of the square (a tag seen nearly face-on is ambiguous: the second solution
/// is the first mirrored about the line of sight). Each solution proposes an object pose
/// X_CO = X_CM · X_OM⁻¹ (X_OM: where the marker sits on the object, from the graph),
/// which is scored by its RMS reprojection error over the corners of *every* marker
/// used. Candidates within `ambiguity_ratio` of the best score are ambiguous; among them
/// the one nearest in rotation to the previous frame's pose wins (temporal continuity),
/// so the pose never flips between the two mirror solutions while the image cannot tell
/// them apart, and a clearly better solution (a tilted tag) still wins at once.
///
/// Several markers are combined by a joint PnP over all their corners: Levenberg–
/// Marquardt (cv::solvePnPRefineLM) from the chosen candidate. A marker whose corners
/// reproject worse than `max_reprojection_error_px` under the joint pose is dropped and
/// the rest solved again; a pose whose RMS error stays above it is rejected (degenerate
/// or wrong detections).

#include <array>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "stages/marker/marker_detector.h"
#include "stages/vision/vision_types.h"

namespace vtp {

/// One marker of an object: its id, side (black square, metres) and pose on the object.
struct ObjectMarker {
  int id = 0;
  double size_m = 0.04;
  Eigen::Isometry3d X_OM = Eigen::Isometry3d::Identity();
};

struct MarkerPoseEstimatorOptions {
  double max_reprojection_error_px = 2.0;  ///< reject poses (and markers) above this RMS
  double ambiguity_ratio = 3.0;  ///< candidates within this factor of the best are ambiguous
  bool refine_lm = true;         ///< joint Levenberg–Marquardt refinement
  int continuity_frames = 30;    ///< how many frames a previous pose is trusted
};

/// The two IPPE solutions of one square marker, best first.
struct SquarePoseSolutions {
  int count = 0;  ///< 0 (failed), 1 or 2
  std::array<Eigen::Isometry3d, 2> X_CM{};
  std::array<double, 2> error_px{};  ///< RMS reprojection over the four corners
};

/// Both IPPE solutions for a square of side `size_m` with `corners` in OpenCV order.
/// The marker frame M: origin at the square's centre, x to the right and y up as printed,
/// z out of the printed face (OpenCV's convention for aruco markers).
SquarePoseSolutions SolveSquare(const std::array<cv::Point2f, 4>& corners, double size_m,
                                const cv::Mat& camera_matrix, const cv::Mat& distortion);

/// The four corners of a square marker in its own frame, OpenCV order.
std::array<Eigen::Vector3d, 4> SquareCorners(double size_m);

/// Angle of the rotation between two poses, radians.
double RotationAngleRad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

class MarkerPoseEstimator {
 public:
  /// `markers` empty: the object is whichever marker has the lowest id in the frame,
  /// with X_OM = identity and side `default_size_m`.
  MarkerPoseEstimator(const cv::Mat& camera_matrix, const cv::Mat& distortion,
                      std::vector<ObjectMarker> markers, double default_size_m,
                      const MarkerPoseEstimatorOptions& options);

  /// Fills out.X_CO, reprojection_error_px, marker_count, markers[] and valid from the
  /// detections of one frame (others' ids are ignored). Returns out.valid.
  bool Estimate(const std::vector<DetectedMarker>& detections, MarkerPose& out);

  /// Forgets the previous pose (a new sequence).
  void Reset() { frames_since_previous_ = -1; }

 private:
  struct Used {
    const DetectedMarker* detection;
    ObjectMarker marker;
  };
  double Rms(const Eigen::Isometry3d& X_CO, const std::vector<Used>& used) const;
  void ObjectPoints(const std::vector<Used>& used, std::vector<cv::Point3d>& object,
                    std::vector<cv::Point2d>& image) const;
  bool Solve(std::vector<Used>& used, Eigen::Isometry3d& X_CO, double& rms);

  cv::Mat camera_matrix_, distortion_;
  std::vector<ObjectMarker> markers_;
  double default_size_m_;
  MarkerPoseEstimatorOptions options_;
  Eigen::Matrix3d previous_R_CO_ = Eigen::Matrix3d::Identity();
  int frames_since_previous_ = -1;  ///< -1: none
  std::vector<Used> used_;
};

}  // namespace vtp
