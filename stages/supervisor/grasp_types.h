#pragma once
/// @file
/// Payloads of the grasp supervisor (stages/supervisor/grasp_supervisor.h): the gripper and
/// tool command of the grasping paper's primitives, and the phase-change event.
///
/// Gripper geometry and signs. The grasp axis a runs from fingertip 1 to fingertip 2;
/// the tool frame sits midway between the fingertips. Each finger's law speaks of its
/// own closing speed c_i (positive: toward the object), c_i = K_i (F_des − F_i). Along a,
/// finger 1 moves at +c_1 and finger 2 at −c_2, so the paper's v_tool = (v1 + v2)/2 and
/// v_gripper = (v1 − v2)/2 (v_i along a) read
///   v_tool_m_s    = (c_1 − c_2)/2   tool velocity along +a,
///   v_gripper_m_s = −(c_1 + c_2)/2  opening rate of each fingertip relative to the tool
///                                   (positive opens; the gap changes at 2·v_gripper_m_s).
/// A plant applies ṡ_1 = v_tool − v_gripper, ṡ_2 = v_tool + v_gripper (s along a).

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "pipeline/fixed_string.h"
#include "stages/fusion/fusion_types.h"

namespace vtp {

/// One control step of the supervisor: what the tool and the gripper should do.
struct GripperCommand {
  static constexpr std::string_view kTypeName = "GripperCommand";
  FusionPhase phase = FusionPhase::kNone;
  /// Tool speed along the approach direction (positive: toward the object); the make
  /// contact primitive's guarded move, 0 once the array's sum exceeds the threshold.
  double approach_speed_m_s = 0;
  double v_tool_m_s = 0;     ///< tool velocity along the grasp axis a (finger 1 → finger 2)
  double v_gripper_m_s = 0;  ///< opening rate of each fingertip (positive opens)
  /// The fingers' own closing speeds c_i behind v_tool and v_gripper (positive closes).
  std::array<double, 2> finger_closing_m_s{};
  /// Reorient: rolling rate about the contact centroid (the cylinder's axis), driving φ → 0.
  double roll_rad_s = 0;
  /// Optical mode, on SLIP: a re-push of finger `repush_finger` (0 or 1; −1 none) inward
  /// along the outward surface normal of its element with the largest force, expressed
  /// in that finger's sensor frame: n = (sin φ, 0, cos φ)·speed (φ the element's angle on
  /// a cylindrical sensor, 0 on a flat array, so n = +z). Its closing component is
  /// already included in v_gripper_m_s; a plant that moves fingers along a only may
  /// ignore this vector.
  std::int32_t repush_finger = -1;
  Eigen::Vector3d repush_m_s = Eigen::Vector3d::Zero();
  bool stop = false;        ///< OVER (force above F_H) or done: every speed above is 0
  std::uint32_t flags = 0;  ///< optical mode: TactileFlag bits (SEARCH, MOVE, TOUCH, SLIP, OVER)
  std::array<double, 2> finger_force_n{};  ///< the forces F_i the command was computed from
  double desired_force_n = 0;              ///< F_des in force (raised by slips in grasp modes)
};

/// A phase change of the supervisor.
struct PhaseEvent {
  static constexpr std::string_view kTypeName = "PhaseEvent";
  FusionPhase from = FusionPhase::kNone;
  FusionPhase to = FusionPhase::kNone;
  FixedString<64> reason;    ///< e.g. "visual servo converged", "timeout in reorient"
  std::int64_t time_ns = 0;  ///< graph time of the change
};

/// "approach", "make_contact", … (the FusionPhase name in snake case).
std::string_view FusionPhaseName(FusionPhase phase);

}  // namespace vtp
