#pragma once
/// @file
/// Point-to-point stereo visual servoing (the grasping paper; docs/vision.md), the pure law.
///
/// Two fixed cameras (eye-to-hand) see a robot point r (a tracked patch, or the midpoint
/// of the fingertip patches) and a target t. In camera i both project to pixels r_i, t_i;
/// the task is e = [r1 − t1; r2 − t2] = 0 (4-vector, px). The robot point P moves with the
/// world-frame velocity v, so ė = J v with the stacked image Jacobian J = [J1; J2] (4×3,
/// px/m). Translation only: a point has no orientation, and a rotation of the tool about
/// the point leaves it where it is; the rotation the tool needs is the tactile side's
/// (issue 6), composed through the null-space projector I − J⁺J of this 3-dof task.
///
///   J_i = ∂π_i/∂p_C · R_CW,   ∂π/∂p_C = [fx/Z, 0, −fx·X/Z²; 0, fy/Z, −fy·Y/Z²]
///   v   = −λ · J⁺_μ · e,      J⁺_μ = V · diag(σ_k / (σ_k² + μ²)) · Uᵀ
///
/// J⁺_μ is the damped least-squares inverse (Nakamura; Chiaverini's variable damping):
/// μ = 0 while the smallest singular value σ_min ≥ ε, and μ² = (1 − (σ_min/ε)²)·μ_max²
/// below, so the law is the exact pseudo-inverse away from singularities and the gain of
/// every direction stays ≤ 1/(2μ) near them. ε = singular_ratio·σ_max and
/// μ_max = damping_ratio·σ_max, relative to the largest singular value so that one
/// default fits any focal length and distance. The singular configuration of a stereo
/// pair is a point on (or near) the line through both optical centres, or cameras that
/// look along the same ray: depth along the common ray is then unobservable.
///
/// The Jacobian needs the point's depth in each camera. It comes from triangulating r1,
/// r2 (midpoint of the two rays' closest approach), or, with depth_m > 0, from a fixed
/// depth along each camera's ray. When the rays are nearly parallel the last good
/// triangulation is kept. Pixels are ideal pinhole pixels: undistort tracked centres
/// first (the stage does, from the camera model). The commanded speed is clipped to
/// max_speed_m_s by scaling the whole vector, so its direction is kept.
///
/// ConvergenceMonitor implements the paper's switch "from vision to touch when the
/// visual velocity falls below 0.5 mm/s in all axes", with a hold time so that one quiet
/// frame does not switch.

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vtp {

/// An ideal pinhole camera and its pose X_WC in the world: what the law needs of one.
struct ServoCamera {
  double fx_px = 600;
  double fy_px = 600;
  double cx_px = 320;
  double cy_px = 240;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};

struct ImageServoLawParams {
  double gain_per_s = 2.0;       ///< λ; the error left at the switch is ≈ threshold / λ
  double singular_ratio = 0.05;  ///< ε / σ_max: damping starts below this σ_min / σ_max
  double damping_ratio = 0.05;   ///< μ_max / σ_max: damping at an exact singularity
  double max_speed_m_s = 0.05;   ///< |v| is clipped to this (direction kept)
  double depth_m = 0;            ///< > 0: fixed depth in both cameras; 0: triangulate
  /// Rays closer to parallel than this (sine of the angle between them) do not triangulate.
  double min_ray_angle_sin = 1e-3;

  /// The fields and their rules; ImageServoParams visits them under these names.
  template <class V>
  void Visit(V& v) {
    v("gain_per_s", gain_per_s, "lambda: v = -lambda J+ e").Positive();
    v("singular_ratio", singular_ratio,
      "damping starts when sigma_min / sigma_max of J falls below this; 0: never damp")
        .NonNegative()
        .Below(1);
    v("damping_ratio", damping_ratio, "damping mu / sigma_max at an exact singularity")
        .InRange(0, 1);
    v("max_speed_m_s", max_speed_m_s, "|v| limit (the direction is kept)").Positive();
    v("depth_m", depth_m, "fixed depth of the robot point in both cameras; 0: triangulate")
        .NonNegative();
    v("min_ray_angle_sin", min_ray_angle_sin,
      "rays closer to parallel (sine of their angle) do not triangulate: the last depth holds")
        .Above(0)
        .Below(1);
  }
};

/// One stereo measurement: robot point and target in each camera, ideal pixels.
struct StereoPoints {
  std::array<Eigen::Vector2d, 2> robot_px{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::array<Eigen::Vector2d, 2> target_px{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
};

/// The law's output for one measurement.
struct ImageServoCommand {
  bool valid = false;                                 ///< false: no depth yet (v is zero)
  Eigen::Vector3d v_W_m_s = Eigen::Vector3d::Zero();  ///< linear velocity of the point, W
  Eigen::Vector4d e_px = Eigen::Vector4d::Zero();     ///< [r1 − t1; r2 − t2]
  double error_norm_px = 0;                           ///< |e|
  std::array<double, 2> camera_error_px{};            ///< |r_i − t_i|
  Eigen::Matrix<double, 4, 3> J = Eigen::Matrix<double, 4, 3>::Zero();  ///< px/m
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();                      ///< robot point used for J
  std::array<double, 2> depth_m{};  ///< Z of that point in each camera
  bool triangulated = false;        ///< depth from this frame's rays (not fixed, not held)
  double sigma_min = 0;             ///< smallest singular value of J, px/m
  double sigma_max = 0;             ///< largest singular value of J, px/m
  double damping = 0;               ///< μ used, px/m (0: exact pseudo-inverse)
  bool speed_limited = false;
};

/// Pixel of the world point p_W in camera `c` (no check that it is in front).
Eigen::Vector2d ProjectPoint(const ServoCamera& c, const Eigen::Vector3d& p_W);

/// ∂pixel/∂p_W (2×3, px/m) of camera `c` at the point p_C given in the camera frame.
Eigen::Matrix<double, 2, 3> PointImageJacobian(const ServoCamera& c, const Eigen::Vector3d& p_C);

/// The world point nearest both rays through pixels px[0] (camera 0) and px[1]
/// (camera 1), the midpoint of their closest approach. False when the rays are closer to
/// parallel than min_ray_angle_sin or the point is not in front of both cameras.
bool TriangulateMidpoint(const std::array<ServoCamera, 2>& cameras,
                         const std::array<Eigen::Vector2d, 2>& px, double min_ray_angle_sin,
                         Eigen::Vector3d& p_W);

/// J⁺_μ of a 4×3 J with the variable damping above; reports σ_min, σ_max and μ.
Eigen::Matrix<double, 3, 4> DampedPseudoInverse(const Eigen::Matrix<double, 4, 3>& J,
                                                double singular_ratio, double damping_ratio,
                                                double& sigma_min, double& sigma_max,
                                                double& damping);

/// The law; holds the last good depth, nothing else. Never allocates.
class ImageServoLaw {
 public:
  ImageServoLaw(const ImageServoLawParams& p, const std::array<ServoCamera, 2>& cameras);

  ImageServoCommand Compute(const StereoPoints& points);
  void Reset() { have_depth_ = false; }

  const ImageServoLawParams& params() const { return p_; }
  const std::array<ServoCamera, 2>& cameras() const { return cameras_; }

 private:
  ImageServoLawParams p_;
  std::array<ServoCamera, 2> cameras_;
  bool have_depth_ = false;
  std::array<double, 2> last_depth_m_{};
};

/// "Visual velocity below threshold in all axes for hold_s" → converged, once.
class ConvergenceMonitor {
 public:
  enum class Transition : std::uint8_t { kNone, kConverged, kResumed };

  ConvergenceMonitor(double speed_threshold_m_s, double hold_s)
      : threshold_m_s_(speed_threshold_m_s), hold_ns_(static_cast<std::int64_t>(hold_s * 1e9)) {}

  /// One command at time t_ns. kConverged when every axis has stayed below the threshold
  /// for hold_s (inclusive), kResumed when a converged loop sees an axis above it again.
  /// An invalid command (no measurement) never counts as quiet: it restarts the hold, and
  /// leaves a converged loop converged (losing sight after the switch to touch is not a
  /// reason to switch back).
  Transition Update(const Eigen::Vector3d& v_m_s, bool valid, std::int64_t t_ns);
  bool converged() const { return converged_; }
  void Reset() {
    converged_ = false;
    quiet_since_ns_ = -1;
  }

 private:
  double threshold_m_s_;
  std::int64_t hold_ns_;
  std::int64_t quiet_since_ns_ = -1;
  bool converged_ = false;
};

}  // namespace vtp
