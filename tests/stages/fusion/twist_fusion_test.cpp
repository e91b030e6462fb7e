#include "stages/fusion/twist_fusion.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace vtp {
namespace {

Vector6d V(double a, double b, double c, double d, double e, double f) {
  Vector6d v;
  v << a, b, c, d, e, f;
  return v;
}

TEST(Skew, IsTheCrossProduct) {
  const Eigen::Vector3d p(1, -2, 3), x(0.5, 4, -1);
  EXPECT_TRUE((Skew(p) * x).isApprox(p.cross(x)));
}

// A hand-computed case: S is 90° about z from W and 1 m along W's x. The sensor moves
// along its own x at 1 m/s and turns about its own z at 1 rad/s.
// R = [[0,−1,0],[1,0,0],[0,0,1]]: v_S = (1,0,0) → R·v_S = (0,1,0); ω_W = R·(0,0,1) = (0,0,1);
// spatial linear part = R·v_S + p × ω_W = (0,1,0) + (1,0,0) × (0,0,1) = (0,1,0) + (0,−1,0) = 0:
// S's origin moves at 1 m/s tangentially on a 1 m circle about W's z axis, so the body
// point at W's origin stands still.
TEST(Adjoint, MatchesHandComputedTransform) {
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).matrix();
  X_WS.translation() = Eigen::Vector3d(1, 0, 0);
  const Vector6d v_S = V(1, 0, 0, 0, 0, 1);
  const Vector6d spatial = Adjoint(X_WS) * v_S;
  EXPECT_NEAR(spatial[0], 0, 1e-12);
  EXPECT_NEAR(spatial[1], 0, 1e-12);
  EXPECT_NEAR(spatial[2], 0, 1e-12);
  EXPECT_NEAR(spatial[5], 1, 1e-12);
  // The same twist at S's origin, re-expressed in W: just rotated.
  EXPECT_TRUE((RotateTwist(X_WS.linear()) * v_S).isApprox(V(0, 1, 0, 0, 0, 1), 1e-12));
}

// The spatial twist against the motion itself: a point fixed on the body has, at the
// instant, world velocity v_W + ω_W × q (q its world position).
TEST(Adjoint, AgreesWithRigidBodyPointVelocities) {
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -0.5).normalized()).matrix();
  X_WS.translation() = Eigen::Vector3d(0.3, -0.2, 0.9);
  const Vector6d v_S = V(0.1, -0.3, 0.2, 0.5, -0.4, 0.25);
  const Vector6d spatial = Adjoint(X_WS) * v_S;
  const Eigen::Vector3d omega_W = X_WS.linear() * v_S.tail<3>();
  const Eigen::Vector3d v_origin_W = X_WS.linear() * v_S.head<3>();  // S's origin
  const Eigen::Vector3d q_S(0.05, 0.02, -0.1);                       // a body point
  const Eigen::Vector3d q_W = X_WS * q_S;
  const Eigen::Vector3d expected = v_origin_W + omega_W.cross(q_W - X_WS.translation());
  EXPECT_TRUE((spatial.head<3>() + omega_W.cross(q_W)).isApprox(expected, 1e-12));
  EXPECT_TRUE(spatial.tail<3>().isApprox(omega_W, 1e-12));
  // Ad of a product is the product of Ads; Ad of the inverse is the inverse.
  EXPECT_TRUE((Adjoint(X_WS) * Adjoint(X_WS.inverse())).isApprox(Matrix6d::Identity(), 1e-12));
}

TEST(BlendProjected, MasksEachModality) {
  const Vector6d p_tact = V(0, 0, 1, 1, 1, 0), p_vis = V(1, 1, 0, 0, 0, 0);
  const Vector6d tact = V(1, 2, 3, 4, 5, 6), vis = V(10, 20, 30, 40, 50, 60);
  EXPECT_EQ(BlendProjected(p_tact, tact, p_vis, vis), V(10, 20, 3, 4, 5, 0));
}

TEST(FuseTwists, PriorityDecidesOverlappingAxes) {
  const Vector6d p_tact = V(1, 0, 1, 0, 0, 0), p_vis = V(1, 1, 0, 0, 0, 0);
  const Vector6d tact = V(1, 2, 3, 4, 5, 6), vis = V(10, 20, 30, 40, 50, 60);
  EXPECT_EQ(FuseTwists(p_tact, tact, p_vis, vis, FusionPriority::kNone), V(11, 20, 3, 0, 0, 0));
  EXPECT_EQ(FuseTwists(p_tact, tact, p_vis, vis, FusionPriority::kTactile), V(1, 20, 3, 0, 0, 0));
  EXPECT_EQ(FuseTwists(p_tact, tact, p_vis, vis, FusionPriority::kVisual), V(10, 20, 3, 0, 0, 0));
}

// The grasping paper's composition with a general primary task: a 2×3 "visual" task J
// on a 3-DoF translation and a tactile velocity as the secondary.
TEST(ComposePrioritized, PrimaryExactAndSecondaryInNullSpace) {
  Eigen::MatrixXd J(2, 3);
  J << 400, 0, -120, 0, 380, 90;  // px/m
  Eigen::VectorXd e(2);
  e << 12, -7;  // px
  Eigen::VectorXd s_tactile(3);
  s_tactile << 0.002, -0.001, 0.004;
  const PrioritizedResult r = ComposePrioritized(J, e, s_tactile);
  EXPECT_EQ(r.rank, 2);
  const Eigen::MatrixXd J_pinv = J.completeOrthogonalDecomposition().pseudoInverse();
  // The primary task's error changes exactly as under −J⁺e alone: J·s = −e.
  EXPECT_TRUE((J * r.s).isApprox(-e, 1e-10));
  EXPECT_TRUE(r.primary.isApprox(-J_pinv * e, 1e-10));
  // The secondary lies in the null space: J·(I − J⁺J)·s = 0 ...
  EXPECT_LT((J * r.secondary).norm(), 1e-10);
  // ... and is the tactile velocity's component there.
  const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(3, 3) - J_pinv * J;
  EXPECT_TRUE(r.secondary.isApprox(N * s_tactile, 1e-10));
  EXPECT_GT(r.secondary.norm(), 1e-4);
}

TEST(ComposePrioritized, DampingShrinksPrimaryButKeepsNullSpaceExact) {
  Eigen::MatrixXd J(2, 3);
  J << 1, 0, 0, 1, 1e-4, 0;  // nearly singular
  Eigen::VectorXd e(2), s(3);
  e << 1, 1.001;
  s << 0.3, -0.2, 0.5;
  const PrioritizedResult exact = ComposePrioritized(J, e, s, 0);
  const PrioritizedResult damped = ComposePrioritized(J, e, s, 0.01);
  EXPECT_GT(exact.primary.norm(), 5.0);   // σ_min ≈ 7e-5 blows the exact step up
  EXPECT_LT(damped.primary.norm(), 2.0);  // damped stays bounded
  EXPECT_LT((J * damped.secondary).norm(), 1e-12);
  EXPECT_EQ(damped.rank, 2);
  // A rank-deficient J: the null space grows to what J cannot see.
  Eigen::MatrixXd J1(2, 3);
  J1 << 1, 0, 0, 2, 0, 0;
  const PrioritizedResult r1 = ComposePrioritized(J1, e, s, 0);
  EXPECT_EQ(r1.rank, 1);
  EXPECT_NEAR(r1.secondary[0], 0, 1e-12);
  EXPECT_NEAR(r1.secondary[1], -0.2, 1e-12);
  EXPECT_NEAR(r1.secondary[2], 0.5, 1e-12);
}

// The projector form is the composition with J = P_primary.
TEST(FuseTwists, ProjectorFormEqualsCompositionWithSelectionJacobian) {
  const Vector6d p_tact = V(0, 0, 1, 1, 1, 0), p_vis = V(1, 1, 1, 0, 0, 0);
  const Vector6d tact = V(1, 2, 3, 4, 5, 6), vis = V(10, 20, 30, 40, 50, 60);
  const Eigen::MatrixXd P = p_tact.asDiagonal();
  const PrioritizedResult r =
      ComposePrioritized(P, -(p_tact.cwiseProduct(tact)), p_vis.cwiseProduct(vis));
  EXPECT_TRUE(r.s.isApprox(FuseTwists(p_tact, tact, p_vis, vis, FusionPriority::kTactile)));
}

}  // namespace
}  // namespace vtp
