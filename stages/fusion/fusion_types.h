#pragma once
/// @file
/// In-process payloads of the control side that leave the process (schemas/vtp): twists,
/// the fusion state and registered contact point clouds. Fixed capacity.

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "pipeline/fixed_string.h"

namespace vtp {

/// A twist V_AB_E: the velocity of frame `body` (B) relative to `base` (A), expressed in
/// `expressed_in` (E), monogram notation (docs/design.md). Linear m/s, angular rad/s.
struct Twist {
  static constexpr std::string_view kTypeName = "Twist";
  FixedString<32> body;
  FixedString<32> base;
  FixedString<32> expressed_in;
  Eigen::Vector3d linear_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rad_s = Eigen::Vector3d::Zero();
};

/// Phases of the grasp supervisor (issue 6); kNone when no supervisor runs.
enum class FusionPhase : std::uint8_t {
  kNone,
  kApproach,
  kMakeContact,
  kReorient,
  kTwoFingerContact,
  kGraspForce,
  kMaintain,
  kManipulate,
  kExplore,
  kRelease,
  kDone,
};

/// What the fusion side is doing: the phase and the task projectors it applies
/// (V_s = P_tact·V_tact + P_vis·V_vis, each projector a 6×6 0/1 diagonal).
struct FusionState {
  static constexpr std::string_view kTypeName = "FusionState";
  FusionPhase phase = FusionPhase::kNone;
  std::int64_t phase_entered_ns = 0;        ///< graph time the phase began
  std::array<double, 6> p_tact_diagonal{};  ///< (vx, vy, vz, ωx, ωy, ωz)
  std::array<double, 6> p_vis_diagonal{};
  bool tactile_priority = true;   ///< which modality the null-space composition favours
  double visual_error_norm = 0;   ///< ‖e‖ of the visual task (px or m, by task)
  double tactile_error_norm = 0;  ///< ‖Δf‖ of the tactile task
};

/// Contact points registered into an object frame during exploration, and the
/// primitive fitted to them.
struct PointCloud {
  static constexpr std::string_view kTypeName = "PointCloud";
  static constexpr int kMaxPoints = 2048;
  enum class Primitive : std::uint8_t { kNone, kPlane, kCylinder };
  FixedString<32> frame;  ///< frame the points are expressed in, e.g. "object"
  std::int32_t count = 0;
  std::array<Eigen::Vector3f, kMaxPoints> points_m{};
  Primitive primitive = Primitive::kNone;
  /// Plane: unit normal (3) and offset d (n·p = d). Cylinder: axis point (3), unit axis
  /// direction (3), radius. Unused entries are 0.
  std::array<double, 7> primitive_parameters{};
  double surface_rms_error_m = 0;  ///< RMS distance of the points to the primitive
};

}  // namespace vtp
