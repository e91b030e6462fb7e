#pragma once
/// @file
/// Payloads of the image servo (stages/image_servo/image_servo.h) besides the Twist it
/// commands: its status every frame and its events (convergence, the paper's switch from
/// vision to touch). Fixed size, no allocation in a ring.

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

namespace vtp {

/// The visual task after one stereo pair.
struct ServoStatus {
  static constexpr std::string_view kTypeName = "ServoStatus";
  /// Both cameras saw the robot point and the target, and a depth was known: the twist is
  /// the law's. False: the twist sent was zero.
  bool valid = false;
  bool converged = false;  ///< speed below the threshold in all axes for the hold time
  /// r_i − t_i per camera, ideal (undistorted) pixels.
  std::array<Eigen::Vector2d, 2> error_px{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  double error_norm_px = 0;                             ///< |e|, e = [r1 − t1; r2 − t2]
  double speed_m_s = 0;                                 ///< |v| commanded
  Eigen::Vector3d robot_W_m = Eigen::Vector3d::Zero();  ///< robot point used for J, in W
  std::array<double, 2> depth_m{};                      ///< its depth in each camera
  bool triangulated = false;  ///< depth from this pair's rays (not fixed or held)
  double sigma_min = 0;       ///< smallest singular value of J, px/m
  double sigma_max = 0;       ///< largest, px/m
  double damping = 0;         ///< μ of the damped pseudo-inverse, px/m (0: exact)
  bool speed_limited = false;
};

/// A change of the visual task's state.
struct ServoEvent {
  static constexpr std::string_view kTypeName = "ServoEvent";
  enum class Kind : std::uint8_t {
    kConverged,  ///< speed stayed below the threshold in all axes for the hold time
    kResumed,    ///< after kConverged, an axis went above the threshold again
  };
  Kind kind = Kind::kConverged;
  double error_norm_px = 0;  ///< |e| at the event
  double speed_m_s = 0;      ///< |v| at the event
};

}  // namespace vtp
