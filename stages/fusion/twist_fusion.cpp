#include "stages/fusion/twist_fusion.h"

#include <Eigen/SVD>

namespace vtp {

Eigen::Matrix3d Skew(const Eigen::Vector3d& p) {
  Eigen::Matrix3d m;
  m << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  return m;
}

Matrix6d Adjoint(const Eigen::Isometry3d& X_WS) {
  const Eigen::Matrix3d R = X_WS.linear();
  Matrix6d ad = Matrix6d::Zero();
  ad.topLeftCorner<3, 3>() = R;
  ad.topRightCorner<3, 3>() = Skew(X_WS.translation()) * R;
  ad.bottomRightCorner<3, 3>() = R;
  return ad;
}

Matrix6d RotateTwist(const Eigen::Matrix3d& R_WS) {
  Matrix6d m = Matrix6d::Zero();
  m.topLeftCorner<3, 3>() = R_WS;
  m.bottomRightCorner<3, 3>() = R_WS;
  return m;
}

Vector6d BlendProjected(const Vector6d& p_tact_diagonal, const Vector6d& v_tact,
                        const Vector6d& p_vis_diagonal, const Vector6d& v_vis) {
  return p_tact_diagonal.cwiseProduct(v_tact) + p_vis_diagonal.cwiseProduct(v_vis);
}

PrioritizedResult ComposePrioritized(const Eigen::MatrixXd& J, const Eigen::VectorXd& e,
                                     const Eigen::VectorXd& s_secondary, double damping,
                                     double rank_tolerance) {
  const Eigen::Index n = J.cols();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double sigma_max = sigma.size() > 0 ? sigma[0] : 0.0;
  Eigen::VectorXd damped_inverse = Eigen::VectorXd::Zero(sigma.size());
  int rank = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    if (sigma[i] > rank_tolerance * sigma_max && sigma[i] > 0) ++rank;
    const double d = sigma[i] * sigma[i] + damping * damping;
    damped_inverse[i] = d > 0 ? sigma[i] / d : 0.0;
  }
  const Eigen::MatrixXd& U = svd.matrixU();
  const Eigen::MatrixXd& V = svd.matrixV();
  PrioritizedResult r;
  r.rank = rank;
  r.primary = -(V.leftCols(sigma.size()) *
                (damped_inverse.asDiagonal() * (U.leftCols(sigma.size()).transpose() * e)));
  const Eigen::MatrixXd V_r = V.leftCols(rank);
  const Eigen::MatrixXd null_projector = Eigen::MatrixXd::Identity(n, n) - V_r * V_r.transpose();
  r.secondary = null_projector * s_secondary;
  r.s = r.primary + r.secondary;
  return r;
}

Vector6d FuseTwists(const Vector6d& p_tact_diagonal, const Vector6d& v_tact,
                    const Vector6d& p_vis_diagonal, const Vector6d& v_vis,
                    FusionPriority priority) {
  const Vector6d tact = p_tact_diagonal.cwiseProduct(v_tact);
  const Vector6d vis = p_vis_diagonal.cwiseProduct(v_vis);
  switch (priority) {
    case FusionPriority::kTactile:
      return tact + (Vector6d::Ones() - p_tact_diagonal).cwiseProduct(vis);
    case FusionPriority::kVisual:
      return vis + (Vector6d::Ones() - p_vis_diagonal).cwiseProduct(tact);
    case FusionPriority::kNone:
      break;
  }
  return tact + vis;
}

}  // namespace vtp
