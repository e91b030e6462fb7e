#pragma once
/// @file
/// Tactile point clouds (framework paper, exploration): contacts registered into the
/// object frame, p_c^o = X_OW·X_WS·p_c^s, kept with a minimum spacing in a bounded
/// cloud, and primitives fitted to them — a plane (SVD of the scatter) and a cylinder
/// (Levenberg–Marquardt on the axis point, direction and radius, initialised from PCA
/// and an algebraic circle fit across each principal direction). The surface error
/// reported is the RMS of the points' distances to the fitted surface.

#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vtp {

/// p_c^o = X_OW·X_WS·p_c^s: a contact on the sensor (S) expressed in the object (O).
Eigen::Vector3d RegisterContact(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                                const Eigen::Vector3d& p_c_S_m);

/// A bounded set of points at least `min_spacing_m` apart (a new point closer than that to
/// any kept point is refused, so resting contacts do not fill the cloud with duplicates).
/// Storage is reserved at construction: Add never allocates.
class ContactCloud {
 public:
  enum class AddResult { kAdded, kTooClose, kFull, kNotFinite };
  ContactCloud(double min_spacing_m, int max_points);

  AddResult Add(const Eigen::Vector3d& p_m);
  void Clear() { points_.clear(); }
  int size() const { return static_cast<int>(points_.size()); }
  int capacity() const { return max_points_; }
  std::span<const Eigen::Vector3d> points() const { return points_; }

 private:
  double min_spacing2_m2_;
  int max_points_;
  std::vector<Eigen::Vector3d> points_;
};

/// n·p = d, |n| = 1.
struct PlaneFit {
  bool ok = false;  ///< false: fewer than 3 points or all on a line
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset_m = 0;
  double rms_m = 0;
};
PlaneFit FitPlane(std::span<const Eigen::Vector3d> points);

/// The cylinder of points at distance radius_m from the line through axis_point_m along
/// axis_direction (unit). axis_point_m is the foot of the points' centroid on the axis.
struct CylinderFit {
  bool ok = false;  ///< false: fewer than 6 points, or no fit converged to a finite radius
  Eigen::Vector3d axis_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_direction = Eigen::Vector3d::UnitZ();
  double radius_m = 0;
  double rms_m = 0;
  /// Standard uncertainty of radius_m from the residuals, as if they were independent:
  /// how well the cloud's extent determines the radius (a narrow arc: poorly). Infinity
  /// when the fit's normal matrix is singular.
  double radius_sigma_m = std::numeric_limits<double>::infinity();
  int iterations = 0;  ///< LM iterations of the chosen start
};
CylinderFit FitCylinder(std::span<const Eigen::Vector3d> points, int max_iterations = 50);

/// One LM run started from a previous fit (the cloud grew a little since): much cheaper
/// than FitCylinder's three starts. Falls back to FitCylinder when `start` is not ok or the
/// run fails.
CylinderFit RefineCylinder(std::span<const Eigen::Vector3d> points, const CylinderFit& start,
                           int max_iterations = 50);

/// Distance of p to the cylinder's surface (signed: > 0 outside).
double CylinderSurfaceDistance(const CylinderFit& c, const Eigen::Vector3d& p);

}  // namespace vtp
