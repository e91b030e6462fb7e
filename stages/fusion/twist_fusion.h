#pragma once
/// @file
/// Twist fusion as pure functions (visuo-tactile framework paper, grasping paper):
/// projector blending, the adjoint from the sensor frame to the world, and prioritized
/// composition of two tasks with a damped pseudo-inverse.
///
/// Twists are 6-vectors ordered (v; ω): linear first, like the projector diagonals of
/// FusionState (vx vy vz ωx ωy ωz).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stages/fusion/tactile_servo_law.h"

namespace vtp {

/// p̂: the skew-symmetric matrix with p̂·x = p × x.
Eigen::Matrix3d Skew(const Eigen::Vector3d& p);

/// Ad_T = [[R, p̂R], [0, R]] for T = X_WS = (R, p), acting on (v; ω): maps a body twist
/// of S (expressed in S) to the spatial twist in W, whose linear part is the velocity of
/// the point of the body that is at W's origin: v_W = R·v_S + p × (R·ω_S).
Matrix6d Adjoint(const Eigen::Isometry3d& X_WS);

/// blkdiag(R, R): the same twist re-expressed in W, still at S's origin (V_WS_S → V_WS_W).
Matrix6d RotateTwist(const Eigen::Matrix3d& R_WS);

/// V_s = P_tact·V_tact + P_vis·V_vis (the framework paper's blend).
Vector6d BlendProjected(const Vector6d& p_tact_diagonal, const Vector6d& v_tact,
                        const Vector6d& p_vis_diagonal, const Vector6d& v_vis);

/// Prioritized parallel composition (grasping paper):
///   s = −J⁺_μ·e + (I − J⁺J)·s_secondary.
/// J⁺_μ = V·diag(σ/(σ² + μ²))·Uᵀ is damped (μ = damping, 0: exact); the null-space
/// projector uses the exact pseudo-inverse of the rank-r part (σ > rank_tolerance·σ_max),
/// so J·(I − J⁺J) = 0 holds whatever the damping: the secondary task never disturbs the
/// primary one.
struct PrioritizedResult {
  Eigen::VectorXd s;
  Eigen::VectorXd primary;    ///< −J⁺_μ·e
  Eigen::VectorXd secondary;  ///< (I − J⁺J)·s_secondary
  int rank = 0;
};
PrioritizedResult ComposePrioritized(const Eigen::MatrixXd& J, const Eigen::VectorXd& e,
                                     const Eigen::VectorXd& s_secondary, double damping = 0,
                                     double rank_tolerance = 1e-9);

/// Which modality wins where both act, in the projector form of the composition.
enum class FusionPriority { kNone, kTactile, kVisual };

/// The projector form used by TwistFusion: the primary task acts on its projector's axes
/// (J = P_primary, e = −P_primary·V_primary, so −J⁺e = P_primary·V_primary) and the
/// secondary fills the rest: s = P_p·V_p + (I − P_p)·P_s·V_s. kNone is BlendProjected.
Vector6d FuseTwists(const Vector6d& p_tact_diagonal, const Vector6d& v_tact,
                    const Vector6d& p_vis_diagonal, const Vector6d& v_vis, FusionPriority priority);

}  // namespace vtp
