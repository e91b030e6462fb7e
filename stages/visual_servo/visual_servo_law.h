#pragma once
/// @file
/// The visual servo laws of the visuo-tactile framework paper (docs/fusion.md), as pure
/// functions of the object pose X_WO (from MarkerPose), the sensor pose X_WS (from the
/// kinematics), the contact point p_c^s on the sensor and the targets.
///
/// Frames (monogram notation, docs/design.md): W world, O object, S sensor (sensor_pose.h: z is
/// the outward surface normal n_s = R_WS·ẑ). Every law returns V_WS_W: the velocity of
/// the sensor frame's origin relative to W and its angular velocity, both expressed in W.
/// A kinematic plant integrates p_WS += v·dt, R_WS = exp([ω]·dt)·R_WS (ω in W, so it
/// multiplies on the left).
///
/// - Approach (P_vis = 1): v = k_p (p_o − p_s), p_o = X_WO·p_target^o − standoff·n_des,
///   and ω = k_ω θ a, the rate of the slerp that turns the sensor normal n_s onto the
///   approach direction n_des = R_WO·d^o (θ the angle, a = n_s × n_des / |n_s × n_des|).
/// - Maintain/adjust (P_vis = diag(1,1,0,0,0,0) in S): slide so that the contact point
///   reaches the desired one on the object. e_W = X_WO·p_c^o − X_WS·p_c^s (the law is often
///   written with the rotations only, R_wo·p_c^o − R_ws·p_c^s; with the translations both points
///   are in W); v_S = R_SW·e_W masked to the sensor's x, y (the tangent plane: normal force and
///   tilt belong to the tactile task), v = R_WS·(k_p v_S). The contact point is assumed
///   to move with the sensor (a fingertip on a larger surface), so e_W decays as e^(−k_p t).
/// - In-hand manipulation (P_vis = 1): the contact p_c^o is fixed in the object frame (the
///   grasp); the contact goes to p_c^w' = X_WO_des·p_c^o (the paper's T_wo·T_oo'·p_c^o)
///   and the object turns to R_WO_des: v_c = k_p (p_c^w' − X_WS·p_c^s),
///   ω = k_ω log(R_WO_des·R_WOᵀ), and the sensor origin, rigidly holding the object, moves
///   with v = v_c + ω × (p_s − p_c^w).
/// - Exploration: maintain/adjust toward a moving desired contact point that follows an
///   S-shaped profile in the object frame, p_c^o(t) = start + u^o·ξ(t) + w^o·η(t), plus its
///   feed-forward velocity R_WO·ṗ_c^o(t) (also masked to the tangent plane).
///
/// Speed limits scale |v| and |ω| down separately, keeping their directions.

#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vtp {

struct VisualServoGains {
  double position_gain_per_s = 2.0;      ///< k_p
  double orientation_gain_per_s = 2.0;   ///< k_ω
  double max_speed_m_s = 0.05;           ///< |v| limit
  double max_angular_speed_rad_s = 1.0;  ///< |ω| limit

  /// The parameters and their rules (pipeline/params.h), as VisualServo names them.
  template <class V>
  void Visit(V& v) {
    v("position_gain_per_s", position_gain_per_s, "k_p of the position error").Positive();
    v("orientation_gain_per_s", orientation_gain_per_s,
      "k_w of the orientation error (slerp rate in approach)")
        .NonNegative();
    v("max_speed_m_s", max_speed_m_s, "|v| limit (direction kept)").Positive();
    v("max_angular_speed_rad_s", max_angular_speed_rad_s, "|w| limit (direction kept)").Positive();
  }
};

/// A sensor twist V_WS_W and what produced it.
struct VisualServoCommand {
  Eigen::Vector3d v_W_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_W_rad_s = Eigen::Vector3d::Zero();
  double position_error_m = 0;  ///< |the position error the law acts on|
  double angle_error_rad = 0;   ///< the orientation error (approach, in-hand), else 0
  bool speed_limited = false;
};

/// Approach targets, in the object frame.
struct ApproachTarget {
  Eigen::Vector3d p_target_O_m = Eigen::Vector3d::Zero();  ///< point to approach
  /// Desired sensor normal (the direction of travel into the object), unit; zero: the line
  /// of sight p_target − p_s.
  Eigen::Vector3d direction_O = Eigen::Vector3d(0, 0, -1);
  double standoff_m = 0;  ///< stop this far short of the point along the direction
};

/// ω that turns unit vector n_from toward unit vector n_to at the slerp rate: the
/// rotation from one to the other is θ about a; ω = gain·θ·a (rad/s, in the vectors'
/// frame). Antiparallel vectors turn about an axis perpendicular to n_from.
Eigen::Vector3d SlerpAngularVelocity(const Eigen::Vector3d& n_from, const Eigen::Vector3d& n_to,
                                     double gain_per_s);

/// The rotation vector (axis·angle) of R, angle in [0, π].
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R);

VisualServoCommand ApproachTwist(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                                 const ApproachTarget& target, const VisualServoGains& gains);

VisualServoCommand MaintainAdjustTwist(
    const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS, const Eigen::Vector3d& p_c_S_m,
    const Eigen::Vector3d& p_c_O_desired_m, const VisualServoGains& gains,
    const Eigen::Vector3d& feedforward_W_m_s = Eigen::Vector3d::Zero());

VisualServoCommand InHandTwist(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                               const Eigen::Vector3d& p_c_S_m, const Eigen::Vector3d& p_c_O_m,
                               const Eigen::Isometry3d& X_WO_desired,
                               const VisualServoGains& gains);

/// The S-shaped sliding profile: ξ advances along u at `speed_m_s` (back and forth over
/// `length_m` when that is > 0, a triangle wave), η = amplitude·sin(2π ξ_travelled / pitch)
/// across it. So the path crosses its centre line twice per pitch and never leaves
/// |η| ≤ amplitude.
struct ExplorationProfile {
  double amplitude_m = 0.005;  ///< lateral half-width
  double pitch_m = 0.01;       ///< along-track distance of one full S (wavelength)
  double speed_m_s = 0.005;    ///< along-track speed
  double length_m = 0;         ///< along-track extent (0: keep going)

  /// The parameters and their rules (pipeline/params.h); VisualServo names speed_m_s
  /// "explore_speed_m_s".
  template <class V>
  void Visit(V& v, std::string_view speed_name = "speed_m_s") {
    v("amplitude_m", amplitude_m, "explore: sideways half-width of the S").NonNegative();
    v("pitch_m", pitch_m, "explore: along-track length of one S period").Positive();
    v(speed_name, speed_m_s, "explore: along-track speed").Positive();
    v("length_m", length_m, "explore: along-track extent, back and forth (0: no end)")
        .NonNegative();
  }

  struct Sample {
    double xi_m = 0;   ///< along u
    double eta_m = 0;  ///< along w
    double xi_dot_m_s = 0;
    double eta_dot_m_s = 0;
  };
  Sample At(double t_s) const;
};

/// Exploration: the desired contact point in O at time t and the maintain/adjust law
/// toward it with the profile's feed-forward velocity. u_O, w_O: unit, orthogonal
/// tangent directions of the sweep in the object frame.
struct ExplorationPath {
  ExplorationProfile profile;
  Eigen::Vector3d start_O_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d u_O = Eigen::Vector3d::UnitX();
  Eigen::Vector3d w_O = Eigen::Vector3d::UnitY();

  Eigen::Vector3d PointAt(double t_s) const;
  Eigen::Vector3d VelocityAt(double t_s) const;  ///< in O
};

VisualServoCommand ExploreTwist(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WS,
                                const Eigen::Vector3d& p_c_S_m, const ExplorationPath& path,
                                double t_s, const VisualServoGains& gains);

}  // namespace vtp
