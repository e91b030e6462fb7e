#pragma once
/// @file
/// PlantModel: the pure closed-loop plant behind PlantSim. A velocity-controlled
/// kinematic arm carries a two-finger parallel gripper; a rigid cylinder (or tube)
/// stands on a mount whose 6-axis force/torque sensor measures what the grasp does to
/// it. No ports, no threads, no allocation: Step() advances one control period.
///
/// Frames (all right-handed, SI):
///   W  world, z up; the mount's top is the plane z = 0.
///   M  the F/T sensor: world-aligned, at (mount_x_m, mount_y_m, 0), the object's base centre.
///   O  object: on its axis (z_O) at mid-height.
///   T  tool: midway between the finger pads; the fingers close along y_T, the left pad
///      at +y_T·opening/2, the right at −y_T·opening/2.
///   S  each array's sensor frame: origin at the centre of the array on the pad's
///      outermost surface, z_S the pad's normal toward the object, x_S = x_T along the
///      columns, y_S along the rows (left: y_S = z_T; right: y_S = −z_T).
///
/// Contact (per finger, analytic): flat pad — the object's axis is projected on the pad
/// plane and clipped to the array's rectangle; the contact is the line there, its centre
/// the clipped segment's midpoint, its penetration R·√(1 − a_z²) − d at that midpoint (d
/// the axis's height above the pad). Cylindrical fingertip (axis along y_S) — the clip is
/// along the rows only, the penetration R + ρ − D between the parallel axes and the
/// contact lies at arc length ρ·α. Normal force = contact_stiffness_n_m × penetration.
///
/// Friction: on the mount each contact is a tangential spring anchored where it touched,
/// capped by the Coulomb cone μ·F_n (beyond it, it slips and the anchor follows). The
/// object leaves the mount when the tool moves up while both fingers press and
/// μ·(F_left + F_right) ≥ m·g; it is then held rigidly by the tool, each finger carrying
/// the weight in proportion to its normal force. If the cone cannot carry it, the object
/// slides down in the grasp (kinetic friction μ·ΣF_n) until it sticks again or lands.
///
/// A cup is the cylinder's geometry with a compliant wall: its stiffness is in series
/// with the pad's, so F = k_c·k_w/(k_c + k_w)·penetration and the wall gives F/k_w; a
/// deflection beyond cup_crush_deflection_m latches `crushed`. A tapered prism (flat pads
/// only) touches a pad with a face: a linear pressure field over a polygon, its force the
/// exact integral (stages/plant/prism_contact.h). Its mass is the empty
/// cup's plus added_mass_kg plus the added_mass_schedule's steps (water poured in).

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stages/plant/plant_params.h"
#include "stages/plant/plant_types.h"
#include "stages/plant/prism_contact.h"

namespace vtp {

class PlantModel {
 public:
  static constexpr int kLeft = 0;
  static constexpr int kRight = 1;

  /// Validates `p` (throws ConfigError) and places everything at its initial pose.
  explicit PlantModel(const PlantParams& p);

  /// Advances one control period: the tool moves by the twist V_WT_W (linear velocity of
  /// T's origin and angular velocity, both in W), the opening by v_gripper_m_s (clamped
  /// to [0, max_opening_m]); then contacts, friction, the object and the F/T reading.
  void Step(const Eigen::Vector3d& v_WT_W_m_s, const Eigen::Vector3d& w_WT_W_rad_s,
            double v_gripper_m_s);

  /// The state after the last Step (or at construction).
  const PlantTruth& truth() const { return truth_; }
  Eigen::Isometry3d X_WT() const;
  Eigen::Isometry3d X_WO() const { return X_WO_; }
  /// Sensor frame of finger `finger` (kLeft, kRight) in W.
  Eigen::Isometry3d X_WS(int finger) const;
  /// Rotation of finger `finger`'s sensor frame S in the tool frame T: x_S = x_T; left
  /// y_S = z_T, z_S = −y_T; right y_S = −z_T, z_S = y_T.
  static Eigen::Matrix3d R_TS(int finger);
  /// Tangential load the object applies to finger `finger`'s sensor, along its surface
  /// x and y (N).
  Eigen::Vector2d SensorShearN(int finger) const { return sensor_shear_n_[finger]; }
  /// Contact-centre velocity on finger `finger`'s sensor surface (m/s).
  Eigen::Vector2d SensorVelocityMS(int finger) const { return sensor_velocity_m_s_[finger]; }

  double dt_s() const { return dt_s_; }
  /// The object's mass now (with the scheduled added mass).
  double mass_kg() const { return mass_kg_; }
  /// Cylindrical fingertip radius (0 resolved), or 0 for a flat pad.
  double fingertip_radius_m() const { return fingertip_radius_m_; }
  FingertipShape fingertip() const { return fingertip_; }
  const PlantParams& params() const { return p_; }
  /// The parsed params().object.
  PlantObjectShape object() const { return object_; }
  /// Finger `finger`'s face contact after the last Step (object: prism; otherwise empty).
  const PrismFaceContact& face_contact(int finger) const { return faces_[finger]; }

 private:
  struct Anchor {
    bool set = false;
    Eigen::Vector3d finger_point_T = Eigen::Vector3d::Zero();
    Eigen::Vector3d object_point_O = Eigen::Vector3d::Zero();
  };

  void MoveObject(double v_z_m_s);
  void UpdateContact(int finger);
  void UpdateFriction(double tool_v_z_m_s);
  void UpdateWrench();
  void Publish();
  double CapacityN() const;

  PlantParams p_;
  PlantObjectShape object_ = PlantObjectShape::kCylinder;
  FingertipShape fingertip_ = FingertipShape::kFlat;
  double normal_stiffness_n_m_;
  double rest_mass_kg_;  ///< the mass the F/T sensor was tared with
  bool crushed_ = false;
  double dt_s_;
  double mass_kg_;
  double fingertip_radius_m_ = 0;
  double time_s_ = 0;
  Eigen::Vector3d p_WT_;
  Eigen::Quaterniond q_WT_;
  double opening_m_;
  Eigen::Isometry3d X_WO_;
  Eigen::Isometry3d X_TO_ = Eigen::Isometry3d::Identity();  ///< while held or sliding
  double slide_velocity_m_s_ = 0;  ///< object's velocity relative to the tool along z_W
  PlantObjectState state_ = PlantObjectState::kOnMount;
  std::array<PlantContactTruth, 2> contacts_{};
  PrismShape prism_;
  std::array<PrismFaceContact, 2> faces_{};
  std::array<Anchor, 2> anchors_{};
  std::array<Eigen::Vector3d, 2> tangent_x_W_{};  ///< sensor-surface axes at the contact
  std::array<Eigen::Vector3d, 2> tangent_y_W_{};
  std::array<Eigen::Vector2d, 2> sensor_shear_n_{};
  std::array<Eigen::Vector2d, 2> sensor_velocity_m_s_{};
  std::array<Eigen::Vector2d, 2> last_xy_m_{};
  Eigen::Vector3d ft_force_n_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d ft_torque_n_m_ = Eigen::Vector3d::Zero();
  PlantTruth truth_;
};

}  // namespace vtp
