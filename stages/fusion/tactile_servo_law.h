#pragma once
/// @file
/// TactileServoLaw: the tactile servo of the visuo-tactile framework paper as a pure
/// algorithm. From one ContactSet it picks a contact, forms the feature error
///
///   Δf = f − f* = [x − x*, y − y*, F − F*, wrap(α − α*)]   (m, m, N, rad),
///
/// with the orientation error wrapped to (−π/2, π/2] (a line's axis has no sign), runs
/// the FeaturePid (u = PID(Δf)), maps u through the fixed inverted sensor Jacobian
///
///   V = J_s⁻¹·u,  J_s⁻¹ = [[ s0,  0,  0,  0],      vx ← Δx
///                          [  0, s1,  0,  0],      vy ← Δy
///                          [  0,  0,−s2,  0],      vz ← −ΔF
///                          [  0,−s3,  0,  0],      ωx ← −Δy
///                          [ s4,  0,  0,  0],      ωy ← Δx
///                          [  0,  0,  0, s5]]      ωz ← Δα
///
/// and masks it with the task projector: V_s^tact = P_tact·V (6×6 diagonal 0/1, order
/// vx vy vz ωx ωy ωz). The result is the sensor's twist V_WS_S (in the sensor frame S).
///
/// Frame and sign convention (the project's, sensor_pose.h): the sensor frame S has x
/// along the array's columns, y along its rows (ContactSet's coordinates) and z = x × y
/// the OUTWARD surface normal, so what the sensor touches lies at +z. Then, against a
/// fixed object: moving S by +x moves the contact centroid by −x (vx = +s0·u_x reduces a
/// positive Δx); moving by +z presses (vz = −s2·u_F lowers a force above its set point);
/// rolling about +x moves the contact toward +y (ωx = −s3·u_y); rolling about +y moves it
/// toward −x (ωy = +s4·u_x); turning about +z turns the contact's axis by −ω (ωz = +s5·u_α).
/// A sensor whose x × y points into its surface flips rows 2, 3, 4: give s2, s3, s4
/// negative.
/// Units: s0, s1, s2, s5 are 1 (the PID gains carry m/s per m, m/s per N, rad/s per rad);
/// s3, s4 are rad/m, the reciprocal of the rolling radius (rotating by dθ about a contact
/// of curvature radius ρ moves it ρ·dθ on the sensor).
///
/// Contact selection: the contact tracked last time (same id) while its force stays
/// above min_force_n, else the strongest one above it. No such contact, or a change of
/// contact, resets the PID; with no contact the twist is zero except vz = −approach_speed_m_s
/// (toward the touched side) to seek contact. A nearly round blob (eccentricity below
/// min_eccentricity) has no meaningful axis: its orientation error is taken as 0.

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "stages/fusion/feature_pid.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct TactileServoLawParams {
  /// f* = [x_m, y_m, force_n, orientation_rad].
  Eigen::Vector4d set_point = Eigen::Vector4d(0, 0, 1.0, 0);
  FeaturePidParams pid;
  /// s0..s5 of J_s⁻¹ (see the file comment).
  Vector6d jacobian_scale = (Vector6d() << 1, 1, 1, 50, 50, 1).finished();
  /// P_tact diagonal (vx vy vz ωx ωy ωz), each 0 or 1.
  Vector6d projector_diagonal = Vector6d::Ones();
  double min_force_n = 0.05;
  double min_eccentricity = 0.2;
  double max_linear_m_s = 0.05;    ///< |v| limit of the twist (direction kept)
  double max_angular_rad_s = 0.5;  ///< |ω| limit of the twist (direction kept)
  double approach_speed_m_s = 0;   ///< +vz without contact; 0: stand still
  /// The rotation turns about the contact centroid p_c = (x, y, 0) rather than S's origin:
  /// the twist at S's origin gets v −= ω × p_c. For a sensor frame whose origin is far
  /// from the contact (taxel (0, 0) at a corner), rolling then does not press or lift.
  bool pivot_at_contact = false;
};

/// The fixed inverted sensor Jacobian J_s⁻¹ (6×4) with the given row scales.
Eigen::Matrix<double, 6, 4> InverseSensorJacobian(const Vector6d& scale);

/// What one step of the law did.
struct TactileServoStep {
  bool in_contact = false;
  bool pid_reset = false;  ///< contact lost, changed or made: the PID restarted
  bool stale = false;      ///< stamp not after the previous one: the previous twist held
  std::int32_t contact_id = -1;
  Eigen::Vector4d measurement = Eigen::Vector4d::Zero();  ///< f
  Eigen::Vector4d error = Eigen::Vector4d::Zero();        ///< Δf = f − f*
  Eigen::Vector4d command = Eigen::Vector4d::Zero();      ///< u = PID(Δf)
  Vector6d twist = Vector6d::Zero();  ///< V_s^tact = P_tact·J_s⁻¹·u, (v; ω) in S
  bool saturated = false;             ///< a PID channel or a twist limit clamped
};

class TactileServoLaw {
 public:
  explicit TactileServoLaw(const TactileServoLawParams& p = {});

  /// One step on the contacts measured at `stamp_ns`.
  TactileServoStep Update(const ContactSet& contacts, std::int64_t stamp_ns);
  void Reset();

  const TactileServoLawParams& params() const { return p_; }
  const FeaturePid& pid() const { return pid_; }
  /// The last step that produced a twist.
  const TactileServoStep& last() const { return last_; }

 private:
  /// Index of the contact to servo on, or −1.
  int Select(const ContactSet& contacts) const;

  TactileServoLawParams p_;
  Eigen::Matrix<double, 6, 4> jacobian_;
  FeaturePid pid_;
  std::int32_t tracked_id_ = -1;
  double held_orientation_rad_ = 0;  ///< last orientation of a blob with an axis
  TactileServoStep last_;
};

}  // namespace vtp
