#include "stages/marker/marker_pose_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace vtp {

namespace {

Eigen::Isometry3d FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  cv::cv2eigen(R, r);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = r;
  X.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return X;
}

void ToRvecTvec(const Eigen::Isometry3d& X, cv::Mat& rvec, cv::Mat& tvec) {
  cv::Mat R;
  const Eigen::Matrix3d r = X.linear();
  cv::eigen2cv(r, R);
  cv::Rodrigues(R, rvec);
  tvec = (cv::Mat_<double>(3, 1) << X.translation().x(), X.translation().y(), X.translation().z());
}

}  // namespace

std::array<Eigen::Vector3d, 4> SquareCorners(double size_m) {
  const double h = size_m / 2;
  return {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0),
          Eigen::Vector3d(-h, -h, 0)};
}

double RotationAngleRad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

SquarePoseSolutions SolveSquare(const std::array<cv::Point2f, 4>& corners, double size_m,
                                const cv::Mat& camera_matrix, const cv::Mat& distortion) {
  SquarePoseSolutions out;
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& p : SquareCorners(size_m)) object.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> image(corners.begin(), corners.end());
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat errors;
  try {
    cv::solvePnPGeneric(object, image, camera_matrix, distortion, rvecs, tvecs, false,
                        cv::SOLVEPNP_IPPE_SQUARE, cv::noArray(), cv::noArray(), errors);
  } catch (const cv::Exception&) {
    return out;  // degenerate corners (collinear, coincident)
  }
  out.count = std::min<int>(2, static_cast<int>(rvecs.size()));
  for (int i = 0; i < out.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.X_CM[k] = FromRvecTvec(rvecs[k], tvecs[k]);
    out.error_px[k] = errors.at<double>(i);
  }
  if (out.count == 2 && out.error_px[1] < out.error_px[0]) {
    std::swap(out.X_CM[0], out.X_CM[1]);
    std::swap(out.error_px[0], out.error_px[1]);
  }
  return out;
}

MarkerPoseEstimator::MarkerPoseEstimator(const cv::Mat& camera_matrix, const cv::Mat& distortion,
                                         std::vector<ObjectMarker> markers, double default_size_m,
                                         const MarkerPoseEstimatorOptions& options)
    : camera_matrix_(camera_matrix.clone()),
      distortion_(distortion.clone()),
      markers_(std::move(markers)),
      default_size_m_(default_size_m),
      options_(options) {
  camera_matrix_.convertTo(camera_matrix_, CV_64F);
  if (!distortion_.empty()) distortion_.convertTo(distortion_, CV_64F);
}

void MarkerPoseEstimator::ObjectPoints(const std::vector<Used>& used,
                                       std::vector<cv::Point3d>& object,
                                       std::vector<cv::Point2d>& image) const {
  object.clear();
  image.clear();
  for (const Used& u : used) {
    const std::array<Eigen::Vector3d, 4> corners_M = SquareCorners(u.marker.size_m);
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector3d p_O = u.marker.X_OM * corners_M[k];
      object.emplace_back(p_O.x(), p_O.y(), p_O.z());
      image.emplace_back(u.detection->corners[k]);
    }
  }
}

double MarkerPoseEstimator::Rms(const Eigen::Isometry3d& X_CO,
                                const std::vector<Used>& used) const {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image, projected;
  ObjectPoints(used, object, image);
  cv::Mat rvec, tvec;
  ToRvecTvec(X_CO, rvec, tvec);
  cv::projectPoints(object, rvec, tvec, camera_matrix_, distortion_, projected);
  double sum = 0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    const cv::Point2d d = projected[i] - image[i];
    sum += d.dot(d);
  }
  return image.empty() ? std::numeric_limits<double>::infinity()
                       : std::sqrt(sum / static_cast<double>(image.size()));
}

bool MarkerPoseEstimator::Solve(std::vector<Used>& used, Eigen::Isometry3d& X_CO, double& rms) {
  struct Candidate {
    Eigen::Isometry3d X_CO;
    double rms;
  };
  std::vector<Candidate> candidates;
  for (const Used& u : used) {
    const SquarePoseSolutions s =
        SolveSquare(u.detection->corners, u.marker.size_m, camera_matrix_, distortion_);
    for (int i = 0; i < s.count; ++i) {
      const Eigen::Isometry3d X = s.X_CM[static_cast<std::size_t>(i)] * u.marker.X_OM.inverse();
      if (X.translation().z() <= 0) continue;  // behind the camera
      candidates.push_back(
          {X, used.size() == 1 ? s.error_px[static_cast<std::size_t>(i)] : Rms(X, used)});
    }
  }
  if (candidates.empty()) return false;
  double best = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) best = std::min(best, c.rms);
  const bool has_previous =
      frames_since_previous_ >= 0 && frames_since_previous_ <= options_.continuity_frames;
  const Candidate* chosen = nullptr;
  double chosen_key = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) {
    if (c.rms > options_.ambiguity_ratio * best + 1e-9) continue;
    const double key = has_previous ? RotationAngleRad(previous_R_CO_, c.X_CO.linear()) : c.rms;
    if (key < chosen_key) {
      chosen_key = key;
      chosen = &c;
    }
  }
  X_CO = chosen->X_CO;
  if (options_.refine_lm) {
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    ObjectPoints(used, object, image);
    cv::Mat rvec, tvec;
    ToRvecTvec(X_CO, rvec, tvec);
    cv::solvePnPRefineLM(object, image, camera_matrix_, distortion_, rvec, tvec);
    const Eigen::Isometry3d refined = FromRvecTvec(rvec, tvec);
    if (refined.translation().allFinite() && refined.translation().z() > 0) X_CO = refined;
  }
  rms = Rms(X_CO, used);
  return true;
}

bool MarkerPoseEstimator::Estimate(const std::vector<DetectedMarker>& detections, MarkerPose& out) {
  used_.clear();
  if (markers_.empty()) {
    const DetectedMarker* lowest = nullptr;
    for (const DetectedMarker& d : detections) {
      if (lowest == nullptr || d.id < lowest->id) lowest = &d;
    }
    if (lowest != nullptr)
      used_.push_back({lowest, {lowest->id, default_size_m_, Eigen::Isometry3d::Identity()}});
  } else {
    for (const ObjectMarker& m : markers_) {
      for (const DetectedMarker& d : detections) {
        if (d.id == m.id) {
          used_.push_back({&d, m});
          break;  // a duplicate id in one frame: the first one
        }
      }
    }
  }
  if (used_.size() > static_cast<std::size_t>(MarkerPose::kMaxMarkers))
    used_.resize(MarkerPose::kMaxMarkers);
  out.valid = false;
  out.marker_count = 0;
  if (frames_since_previous_ >= 0) ++frames_since_previous_;
  Eigen::Isometry3d X_CO;
  double rms = 0;
  bool solved = !used_.empty() && Solve(used_, X_CO, rms);
  // Drop markers that disagree with the joint pose, then solve again once.
  if (solved && used_.size() > 1) {
    std::vector<Used> kept;
    for (const Used& u : used_) {
      if (Rms(X_CO, {u}) <= options_.max_reprojection_error_px) kept.push_back(u);
    }
    if (kept.size() != used_.size()) {
      used_ = std::move(kept);
      solved = !used_.empty() && Solve(used_, X_CO, rms);
    }
  }
  if (!solved || !(rms <= options_.max_reprojection_error_px)) return false;

  out.valid = true;
  out.X_CO = Pose3::FromIsometry(X_CO);
  out.reprojection_error_px = rms;
  out.marker_count = static_cast<std::int32_t>(used_.size());
  for (std::size_t i = 0; i < used_.size(); ++i) {
    MarkerObservation& o = out.markers[i];
    o.id = used_[i].detection->id;
    for (std::size_t k = 0; k < 4; ++k) {
      o.corners_px[k] =
          Eigen::Vector2f(used_[i].detection->corners[k].x, used_[i].detection->corners[k].y);
    }
    o.X_CM = Pose3::FromIsometry(X_CO * used_[i].marker.X_OM);
    o.reprojection_error_px = Rms(X_CO, {used_[i]});
  }
  previous_R_CO_ = X_CO.linear();
  frames_since_previous_ = 0;
  return true;
}

}  // namespace vtp
