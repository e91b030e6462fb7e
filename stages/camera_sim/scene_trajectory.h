#pragma once
/// @file
/// Scripted rigid motions of CameraSim's object and patches.
///
/// A pose is a position (x, y, z) and roll, pitch, yaw angles; its rotation is
/// R = Rz(yaw)·Ry(pitch)·Rx(roll)·R_face, R_face = Rx(π), about the axes of the parent
/// frame (the camera, for the object), so that all angles 0 make the plane face the
/// camera upright: its z axis points at the camera and its +y (texture top) is image up.
/// Motions:
///   static      the start pose
///   linear      position + velocity·t, angles + rates·t
///   circular    position + radius·(cos ωt − 1, sin ωt, 0), ω = 2π/period (a circle
///               parallel to the image plane through the start), angles + rates·t
///   sinusoidal  position + amplitude·sin ωt per axis, angles + amplitude·sin ωt

#include <cmath>
#include <functional>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

namespace vtp {

enum class TrajectoryKind { kStatic, kLinear, kCircular, kSinusoidal };
inline constexpr std::string_view kTrajectoryNames = "static, linear, circular, sinusoidal";
bool ParseTrajectory(std::string_view name, TrajectoryKind* out);

struct TrajectoryParams {
  std::string motion = "static";
  double x_m = 0, y_m = 0, z_m = 0;
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  double velocity_x_m_s = 0, velocity_y_m_s = 0, velocity_z_m_s = 0;
  double roll_rate_rad_s = 0, pitch_rate_rad_s = 0, yaw_rate_rad_s = 0;
  double radius_m = 0.02;
  double period_s = 4;
  double amplitude_x_m = 0, amplitude_y_m = 0, amplitude_z_m = 0;
  double amplitude_roll_rad = 0, amplitude_pitch_rad = 0, amplitude_yaw_rad = 0;

  /// Visits every field as `<prefix><field>` (e.g. object_x_m); `what` names the body in docs.
  /// Rules: motion is one of kTrajectoryNames, every number is finite, period_s > 0 for a
  /// circular or sinusoidal motion, radius_m >= 0 for a circular one. They hold only
  /// while `active()` is true (a patch without a name has no trajectory); no `active`:
  /// always.
  template <class V>
  void Visit(V& v, const std::string& prefix, const std::string& what,
             std::function<bool()> active = nullptr);
};

/// The pose X_PB of the body B in its parent P at time t_s. With `facing` false the
/// rotation is Rz(yaw)·Ry(pitch)·Rx(roll) alone (all angles 0: B's axes are P's), for
/// a patch attached to the object.
Eigen::Isometry3d TrajectoryPose(const TrajectoryParams& p, double t_s, bool facing = true);
/// Rotation of angles (roll, pitch, yaw) with the facing convention above.
Eigen::Matrix3d FacingRotation(double roll_rad, double pitch_rad, double yaw_rad);

template <class V>
void TrajectoryParams::Visit(V& v, const std::string& prefix, const std::string& what,
                             std::function<bool()> active) {
  const auto n = [&](const char* field) { return prefix + field; };
  // `ok` must hold while the trajectory is active.
  const auto when = [active](auto ok) {
    return [active, ok](const auto& value) { return (active && !active()) || ok(value); };
  };
  const auto finite = when([](double x) { return std::isfinite(x); });
  v(n("motion"), motion, what + ": static | linear | circular | sinusoidal")
      .Satisfies("one of: " + std::string(kTrajectoryNames), when([](const std::string& m) {
                   TrajectoryKind kind;
                   return ParseTrajectory(m, &kind);
                 }));
  v(n("x_m"), x_m, what + ": start position x (right)").Satisfies("finite", finite);
  v(n("y_m"), y_m, what + ": start position y (down)").Satisfies("finite", finite);
  v(n("z_m"), z_m, what + ": start position z (along the optical axis)")
      .Satisfies("finite", finite);
  v(n("roll_rad"), roll_rad, what + ": start tilt about x (0: facing the camera)")
      .Satisfies("finite", finite);
  v(n("pitch_rad"), pitch_rad, what + ": start tilt about y").Satisfies("finite", finite);
  v(n("yaw_rad"), yaw_rad, what + ": start rotation about the optical axis")
      .Satisfies("finite", finite);
  v(n("velocity_x_m_s"), velocity_x_m_s, what + ": linear: velocity along x")
      .Satisfies("finite", finite);
  v(n("velocity_y_m_s"), velocity_y_m_s, what + ": linear: velocity along y")
      .Satisfies("finite", finite);
  v(n("velocity_z_m_s"), velocity_z_m_s, what + ": linear: velocity along z")
      .Satisfies("finite", finite);
  v(n("roll_rate_rad_s"), roll_rate_rad_s, what + ": linear, circular: roll rate")
      .Satisfies("finite", finite);
  v(n("pitch_rate_rad_s"), pitch_rate_rad_s, what + ": linear, circular: pitch rate")
      .Satisfies("finite", finite);
  v(n("yaw_rate_rad_s"), yaw_rate_rad_s, what + ": linear, circular: yaw rate")
      .Satisfies("finite", finite);
  v(n("radius_m"), radius_m, what + ": circular: radius of the circle")
      .Satisfies("finite", finite)
      .Satisfies(">= 0 m for a circular motion",
                 when([this](double r) { return motion != "circular" || r >= 0; }));
  v(n("period_s"), period_s, what + ": circular, sinusoidal: period")
      .Satisfies("finite", finite)
      .Satisfies("> 0 s for a circular or sinusoidal motion", when([this](double p) {
                   return (motion != "circular" && motion != "sinusoidal") || p > 0;
                 }));
  v(n("amplitude_x_m"), amplitude_x_m, what + ": sinusoidal: amplitude along x")
      .Satisfies("finite", finite);
  v(n("amplitude_y_m"), amplitude_y_m, what + ": sinusoidal: amplitude along y")
      .Satisfies("finite", finite);
  v(n("amplitude_z_m"), amplitude_z_m, what + ": sinusoidal: amplitude along z")
      .Satisfies("finite", finite);
  v(n("amplitude_roll_rad"), amplitude_roll_rad, what + ": sinusoidal: roll amplitude")
      .Satisfies("finite", finite);
  v(n("amplitude_pitch_rad"), amplitude_pitch_rad, what + ": sinusoidal: pitch amplitude")
      .Satisfies("finite", finite);
  v(n("amplitude_yaw_rad"), amplitude_yaw_rad, what + ": sinusoidal: yaw amplitude")
      .Satisfies("finite", finite);
}

}  // namespace vtp
