#include "stages/visual_servo/point_cloud_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "pipeline/check.h"

namespace vtp {

namespace {

struct Pca {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns, variance descending
  Eigen::Vector3d singular = Eigen::Vector3d::Zero();
};

Pca PrincipalAxes(std::span<const Eigen::Vector3d> points) {
  Pca pca;
  for (const Eigen::Vector3d& p : points) pca.centroid += p;
  pca.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = p - pca.centroid;
    scatter += q * q.transpose();
  }
  // The scatter's eigenvectors are the right singular vectors of the centred points (the
  // SVD of the plane fit); its eigenvalues, ascending, are their squared singular values.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  for (int k = 0; k < 3; ++k) {
    pca.axes.col(k) = eig.eigenvectors().col(2 - k);
    pca.singular[k] = std::sqrt(std::max(eig.eigenvalues()[2 - k], 0.0));
  }
  return pca;
}

/// The cylinder model in a local frame (origin c0, rotation R0 whose z is the start axis):
/// axis point c0 + R0·(x0, y0, 0), direction R0·normalize(α, β, 1), radius r.
struct LocalCylinder {
  Eigen::Vector3d c0;
  Eigen::Matrix3d R0;

  void Decode(const Eigen::Matrix<double, 5, 1>& x, Eigen::Vector3d& point,
              Eigen::Vector3d& direction) const {
    point = c0 + R0 * Eigen::Vector3d(x[0], x[1], 0);
    direction = (R0 * Eigen::Vector3d(x[2], x[3], 1)).normalized();
  }
  static double Residual(const Eigen::Vector3d& point, const Eigen::Vector3d& direction,
                         double radius, const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - point;
    return (q - q.dot(direction) * direction).norm() - radius;
  }
  double Cost(std::span<const Eigen::Vector3d> points, const Eigen::Matrix<double, 5, 1>& x) const {
    Eigen::Vector3d point, direction;
    Decode(x, point, direction);
    double sum = 0;
    for (const Eigen::Vector3d& p : points) {
      const double r = Residual(point, direction, x[4], p);
      sum += r * r;
    }
    return sum;
  }
};

/// Kåsa's algebraic circle fit of the points projected across `axis`: the start.
bool CircleStart(std::span<const Eigen::Vector3d> points, const LocalCylinder& frame,
                 Eigen::Matrix<double, 5, 1>& x) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d l = frame.R0.transpose() * (p - frame.c0);
    const Eigen::Vector3d row(l.x(), l.y(), 1);
    const double rhs = -(l.x() * l.x() + l.y() * l.y());
    A += row * row.transpose();
    b += row * rhs;
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  const double cx = -s[0] / 2;
  const double cy = -s[1] / 2;
  const double r2 = cx * cx + cy * cy - s[2];
  if (!s.allFinite() || !(r2 > 0)) return false;
  x << cx, cy, 0, 0, std::sqrt(r2);
  return true;
}

LocalCylinder FrameAlong(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis) {
  LocalCylinder frame;
  frame.c0 = origin;
  const Eigen::Vector3d e1 = axis.unitOrthogonal();
  frame.R0.col(0) = e1;
  frame.R0.col(1) = axis.cross(e1);
  frame.R0.col(2) = axis;
  return frame;
}

/// The normal equations J^T J, J^T r of the residuals at x (central differences, no n x 5
/// matrix).
void NormalEquations(std::span<const Eigen::Vector3d> points, const LocalCylinder& frame,
                     const Eigen::Matrix<double, 5, 1>& x, Eigen::Matrix<double, 5, 5>& JtJ,
                     Eigen::Matrix<double, 5, 1>& Jtr) {
  JtJ.setZero();
  Jtr.setZero();
  const double scale = std::max(x[4], 1e-6);
  std::array<double, 5> h{};
  std::array<Eigen::Vector3d, 5> pp, dp, pm, dm;
  for (int k = 0; k < 5; ++k) {
    h[static_cast<std::size_t>(k)] = 1e-6 * ((k == 2 || k == 3) ? 1.0 : scale);
    Eigen::Matrix<double, 5, 1> xp = x, xm = x;
    xp[k] += h[static_cast<std::size_t>(k)];
    xm[k] -= h[static_cast<std::size_t>(k)];
    frame.Decode(xp, pp[static_cast<std::size_t>(k)], dp[static_cast<std::size_t>(k)]);
    frame.Decode(xm, pm[static_cast<std::size_t>(k)], dm[static_cast<std::size_t>(k)]);
  }
  Eigen::Vector3d point, direction;
  frame.Decode(x, point, direction);
  for (const Eigen::Vector3d& p : points) {
    const double r = LocalCylinder::Residual(point, direction, x[4], p);
    Eigen::Matrix<double, 5, 1> j;
    for (int k = 0; k < 5; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const double rp = LocalCylinder::Residual(pp[uk], dp[uk], x[4] + (k == 4 ? h[uk] : 0), p);
      const double rm = LocalCylinder::Residual(pm[uk], dm[uk], x[4] - (k == 4 ? h[uk] : 0), p);
      j[k] = (rp - rm) / (2 * h[uk]);
    }
    JtJ += j * j.transpose();
    Jtr += j * r;
  }
}

/// Levenberg–Marquardt from x in `frame`; the axis point reported is the foot of `centroid`.
CylinderFit RunLm(std::span<const Eigen::Vector3d> points, const LocalCylinder& frame,
                  Eigen::Matrix<double, 5, 1> x, const Eigen::Vector3d& centroid,
                  int max_iterations) {
  CylinderFit fit;
  double cost = frame.Cost(points, x);
  double lambda = 1e-3;
  int it = 0;
  bool converged = false;
  while (it < max_iterations && !converged) {
    ++it;
    const double scale = std::max(x[4], 1e-6);
    Eigen::Matrix<double, 5, 5> JtJ;
    Eigen::Matrix<double, 5, 1> Jtr;
    NormalEquations(points, frame, x, JtJ, Jtr);
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix<double, 5, 5> A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const Eigen::Matrix<double, 5, 1> step = A.ldlt().solve(-Jtr);
      const Eigen::Matrix<double, 5, 1> candidate = x + step;
      const double c = step.allFinite() ? frame.Cost(points, candidate) : cost + 1;
      if (c < cost) {
        const double drop = cost - c;
        x = candidate;
        cost = c;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        converged = drop <= 1e-14 * std::max(cost, 1e-30) || step.norm() < 1e-12 * scale;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  Eigen::Vector3d point, direction;
  frame.Decode(x, point, direction);
  if (!std::isfinite(x[4]) || x[4] <= 0 || !point.allFinite() || !direction.allFinite()) return fit;
  fit.ok = true;
  fit.radius_m = x[4];
  fit.axis_direction = direction;
  fit.axis_point_m = point + (centroid - point).dot(direction) * direction;
  fit.rms_m = std::sqrt(cost / static_cast<double>(points.size()));
  fit.iterations = it;
  // Standard uncertainty of the radius: sigma^2 (J^T J)^-1 at the solution, sigma^2 the
  // residual variance with 5 parameters fitted.
  if (points.size() > 5) {
    Eigen::Matrix<double, 5, 5> JtJ;
    Eigen::Matrix<double, 5, 1> Jtr;
    NormalEquations(points, frame, x, JtJ, Jtr);
    const Eigen::Matrix<double, 5, 5> covariance_unit = JtJ.inverse();
    const double variance = cost / static_cast<double>(points.size() - 5);
    const double radius_variance = variance * covariance_unit(4, 4);
    if (std::isfinite(radius_variance) && radius_variance >= 0)
      fit.radius_sigma_m = std::sqrt(radius_variance);
  }
  return fit;
}

CylinderFit FitFrom(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& centroid,
                    const Eigen::Vector3d& axis, int max_iterations) {
  const LocalCylinder frame = FrameAlong(centroid, axis);
  Eigen::Matrix<double, 5, 1> x;
  if (!CircleStart(points, frame, x)) return CylinderFit{};
  return RunLm(points, frame, x, centroid, max_iterations);
}

void CanonicalDirection(CylinderFit& fit) {
  Eigen::Index k = 0;
  fit.axis_direction.cwiseAbs().maxCoeff(&k);
  if (fit.axis_direction[k] < 0) fit.axis_direction = -fit.axis_direction;
}

}  // namespace

Eigen::Vector3d RegisterContact(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                                const Eigen::Vector3d& p_c_S_m) {
  return X_WO.inverse() * (X_WS * p_c_S_m);
}

ContactCloud::ContactCloud(double min_spacing_m, int max_points)
    : min_spacing2_m2_(min_spacing_m * min_spacing_m), max_points_(max_points) {
  VTP_CHECK(max_points > 0);
  points_.reserve(static_cast<std::size_t>(max_points));
}

ContactCloud::AddResult ContactCloud::Add(const Eigen::Vector3d& p_m) {
  if (!p_m.allFinite()) return AddResult::kNotFinite;
  for (const Eigen::Vector3d& q : points_) {
    if ((q - p_m).squaredNorm() < min_spacing2_m2_) return AddResult::kTooClose;
  }
  if (size() >= max_points_) return AddResult::kFull;
  points_.push_back(p_m);
  return AddResult::kAdded;
}

PlaneFit FitPlane(std::span<const Eigen::Vector3d> points) {
  PlaneFit fit;
  if (points.size() < 3) return fit;
  const Pca pca = PrincipalAxes(points);
  if (!(pca.singular[1] > 1e-12 * std::max(pca.singular[0], 1e-300))) return fit;  // a line
  fit.normal = pca.axes.col(2);
  // Deterministic sign: the largest component of the normal is positive.
  Eigen::Index k = 0;
  fit.normal.cwiseAbs().maxCoeff(&k);
  if (fit.normal[k] < 0) fit.normal = -fit.normal;
  fit.offset_m = fit.normal.dot(pca.centroid);
  double sum = 0;
  for (const Eigen::Vector3d& p : points) {
    const double d = fit.normal.dot(p) - fit.offset_m;
    sum += d * d;
  }
  fit.rms_m = std::sqrt(sum / static_cast<double>(points.size()));
  fit.ok = true;
  return fit;
}

CylinderFit FitCylinder(std::span<const Eigen::Vector3d> points, int max_iterations) {
  CylinderFit best;
  if (points.size() < 6) return best;
  const Pca pca = PrincipalAxes(points);
  // The axis is one of the principal directions of a patch (along the length, across
  // the arc, or through a short full ring): try each and keep the best fit.
  for (int k = 0; k < 3; ++k) {
    const CylinderFit fit = FitFrom(points, pca.centroid, pca.axes.col(k), max_iterations);
    if (fit.ok && (!best.ok || fit.rms_m < best.rms_m)) best = fit;
  }
  if (best.ok) CanonicalDirection(best);
  return best;
}

CylinderFit RefineCylinder(std::span<const Eigen::Vector3d> points, const CylinderFit& start,
                           int max_iterations) {
  if (!start.ok || points.size() < 6) return FitCylinder(points, max_iterations);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  const LocalCylinder frame = FrameAlong(start.axis_point_m, start.axis_direction.normalized());
  Eigen::Matrix<double, 5, 1> x;
  x << 0, 0, 0, 0, start.radius_m;
  CylinderFit fit = RunLm(points, frame, x, centroid, max_iterations);
  if (!fit.ok) return FitCylinder(points, max_iterations);
  CanonicalDirection(fit);
  return fit;
}

double CylinderSurfaceDistance(const CylinderFit& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - c.axis_point_m;
  return (q - q.dot(c.axis_direction) * c.axis_direction).norm() - c.radius_m;
}

}  // namespace vtp
