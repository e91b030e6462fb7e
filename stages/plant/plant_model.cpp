#include "stages/plant/plant_model.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "pipeline/check.h"
#include "pipeline/params.h"
#include "stages/tactile/axis_angle.h"

namespace vtp {
namespace {

PlantParams Validated(const PlantParams& p) {
  ValidateParams(p);
  return p;
}

PrismShape PrismOf(const PlantParams& p) {
  return {p.object_radius_m, p.object_height_m, p.prism_taper_rad};
}

/// Mass at time `t_s`: the object's, the fixed added mass and the schedule's additions so
/// far (each a step, or a linear ramp over pour_s from its time).
double MassKg(const PlantParams& p, double t_s) {
  PlantObjectShape shape{};
  VTP_CHECK(ParsePlantObject(p.object, shape));
  double added_kg = p.added_mass_kg;
  for (std::size_t i = 0; i + 1 < p.added_mass_schedule.size(); i += 2) {
    const double since_s = t_s - p.added_mass_schedule[i];
    if (since_s < 0) continue;
    const double fraction = p.pour_s > 0 ? std::min(1.0, since_s / p.pour_s) : 1.0;
    added_kg += fraction * p.added_mass_schedule[i + 1];
  }
  if (shape == PlantObjectShape::kCup) return p.cup_mass_kg + added_kg;
  if (shape == PlantObjectShape::kPrism) {
    return p.object_density_kg_m3 * PrismOf(p).VolumeM3() + added_kg;
  }
  const double r = p.object_radius_m;
  double area_m2 = M_PI * r * r;
  if (shape == PlantObjectShape::kTube) {
    const double inner = r - p.tube_wall_m;
    area_m2 -= M_PI * inner * inner;
  }
  return p.object_density_kg_m3 * area_m2 * p.object_height_m + added_kg;
}

/// Narrows [s0, s1] to the s where |c + s·a| ≤ limit; false when nothing is left.
bool ClipAxis(double c, double a, double limit, double& s0, double& s1) {
  if (std::abs(a) < 1e-12) return std::abs(c) <= limit && s0 <= s1;
  double lo = (-limit - c) / a, hi = (limit - c) / a;
  if (lo > hi) std::swap(lo, hi);
  s0 = std::max(s0, lo);
  s1 = std::min(s1, hi);
  return s0 < s1;
}

/// Height of the object's lowest point above z = 0 of W.
double LowestZ(const Eigen::Isometry3d& X_WO, double radius_m, double height_m) {
  const double cz = std::clamp(X_WO.linear()(2, 2), -1.0, 1.0);
  return X_WO.translation().z() - 0.5 * height_m * std::abs(cz) -
         radius_m * std::sqrt(std::max(0.0, 1 - cz * cz));
}

}  // namespace

PlantModel::PlantModel(const PlantParams& p)
    : p_(Validated(p)),
      dt_s_(1 / p_.control_rate_hz),
      mass_kg_(MassKg(p_, 0)),
      p_WT_(p_.tool_x_m, p_.tool_y_m, p_.tool_z_m),
      opening_m_(p_.opening_m) {
  VTP_CHECK(ParseFingertip(p_.fingertip, fingertip_));
  VTP_CHECK(ParsePlantObject(p_.object, object_));
  prism_ = PrismOf(p_);
  normal_stiffness_n_m_ = p_.contact_stiffness_n_m;
  if (object_ == PlantObjectShape::kCup) {  // pad and wall in series
    normal_stiffness_n_m_ = p_.contact_stiffness_n_m * p_.cup_wall_stiffness_n_m /
                            (p_.contact_stiffness_n_m + p_.cup_wall_stiffness_n_m);
  }
  rest_mass_kg_ = mass_kg_;
  if (fingertip_ == FingertipShape::kCylinder) {
    fingertip_radius_m_ =
        p_.fingertip_radius_m > 0 ? p_.fingertip_radius_m : p_.cols * p_.pitch_m / (2 * M_PI);
  }
  q_WT_ = Eigen::AngleAxisd(p_.tool_yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(p_.tool_pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(p_.tool_roll_rad, Eigen::Vector3d::UnitX());
  X_WO_ = Eigen::Isometry3d::Identity();
  X_WO_.translation() = Eigen::Vector3d(p_.mount_x_m, p_.mount_y_m, 0.5 * p_.object_height_m);
  for (int f = 0; f < 2; ++f) {
    sensor_shear_n_[f].setZero();
    sensor_velocity_m_s_[f].setZero();
    last_xy_m_[f].setZero();
    UpdateContact(f);
  }
  UpdateFriction(0);
  UpdateWrench();
  Publish();
}

Eigen::Isometry3d PlantModel::X_WT() const {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = q_WT_.toRotationMatrix();
  x.translation() = p_WT_;
  return x;
}

Eigen::Matrix3d PlantModel::R_TS(int finger) {
  Eigen::Matrix3d r;
  if (finger == kLeft) {
    r.col(0) = Eigen::Vector3d::UnitX();
    r.col(1) = Eigen::Vector3d::UnitZ();
    r.col(2) = -Eigen::Vector3d::UnitY();
  } else {
    r.col(0) = Eigen::Vector3d::UnitX();
    r.col(1) = -Eigen::Vector3d::UnitZ();
    r.col(2) = Eigen::Vector3d::UnitY();
  }
  return r;
}

Eigen::Isometry3d PlantModel::X_WS(int finger) const {
  Eigen::Isometry3d X_TS = Eigen::Isometry3d::Identity();
  X_TS.linear() = R_TS(finger);
  X_TS.translation() = Eigen::Vector3d(0, (finger == kLeft ? 0.5 : -0.5) * opening_m_, 0);
  return X_WT() * X_TS;
}

void PlantModel::Step(const Eigen::Vector3d& v_WT_W_m_s, const Eigen::Vector3d& w_WT_W_rad_s,
                      double v_gripper_m_s) {
  time_s_ += dt_s_;
  mass_kg_ = MassKg(p_, time_s_);
  p_WT_ += v_WT_W_m_s * dt_s_;
  const double angle_rad = w_WT_W_rad_s.norm() * dt_s_;
  if (angle_rad > 0) {
    q_WT_ = Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, w_WT_W_rad_s.normalized())) * q_WT_;
    q_WT_.normalize();
  }
  opening_m_ = std::clamp(opening_m_ + v_gripper_m_s * dt_s_, 0.0, p_.max_opening_m);

  MoveObject(v_WT_W_m_s.z());
  for (int f = 0; f < 2; ++f) UpdateContact(f);
  UpdateFriction(v_WT_W_m_s.z());
  UpdateWrench();
  Publish();
}

void PlantModel::MoveObject(double /*tool_v_z_m_s*/) {
  if (state_ == PlantObjectState::kOnMount) return;
  X_WO_ = X_WT() * X_TO_;
  if (state_ == PlantObjectState::kSliding) {
    X_WO_.translation().z() += slide_velocity_m_s_ * dt_s_;
  }
  const double lowest_m = object_ == PlantObjectShape::kPrism
                              ? prism_.LowestZ(X_WO_)
                              : LowestZ(X_WO_, p_.object_radius_m, p_.object_height_m);
  if (lowest_m <= 0) {  // landed (or pushed down) on the mount
    X_WO_.translation().z() -= lowest_m;
    state_ = PlantObjectState::kOnMount;
    slide_velocity_m_s_ = 0;
  }
  X_TO_ = X_WT().inverse() * X_WO_;
}

void PlantModel::UpdateContact(int finger) {
  PlantContactTruth& c = contacts_[finger];
  const Eigen::Isometry3d X_WS_now = X_WS(finger);
  const Eigen::Isometry3d X_SO = X_WS_now.inverse() * X_WO_;
  const Eigen::Vector3d axis_c = X_SO.translation();
  const Eigen::Vector3d a = X_SO.linear().col(2);
  const double half_x_m = 0.5 * p_.cols * p_.pitch_m, half_y_m = 0.5 * p_.rows * p_.pitch_m;
  const double x0_m = 0.5 * (p_.cols - 1) * p_.pitch_m, y0_m = 0.5 * (p_.rows - 1) * p_.pitch_m;
  const double radius_m = p_.object_radius_m;
  double s0 = -0.5 * p_.object_height_m, s1 = 0.5 * p_.object_height_m;
  const bool was_in_contact = c.in_contact;
  const Eigen::Vector2d last_xy = last_xy_m_[finger];
  c = PlantContactTruth{};

  Eigen::Vector3d point_S, normal_S, tx_S, ty_S = Eigen::Vector3d::UnitY();
  double penetration_m = 0;
  if (object_ == PlantObjectShape::kPrism) {
    PrismFaceContact& face = faces_[finger];
    face =
        FaceContactOnPad(prism_, X_SO, p_.rows, p_.cols, p_.pitch_m, p_.prism_face_stiffness_pa_m);
    if (!face.in_contact) return;
    penetration_m = face.max_penetration_m;
    point_S = Eigen::Vector3d(face.centroid_m.x() - x0_m, face.centroid_m.y() - y0_m, 0);
    normal_S = Eigen::Vector3d::UnitZ();
    tx_S = Eigen::Vector3d::UnitX();
    c.x_m = face.centroid_m.x();
    c.y_m = face.centroid_m.y();
    c.orientation_rad = face.orientation_rad;
    c.line_length_m = face.length_m;
  } else if (fingertip_ == FingertipShape::kFlat) {
    // The cylinder's line nearest the pad: at axis parameter s its lowest point lies
    // depth(s) = r·cos − (axis_c.z + s·a.z) below the pad's plane, and over the pad at the
    // axis's trace shifted by r·a.z/cos along it. A pad pitched against the axis
    // (a.z() ≠ 0) is pressed deeper at one end: the contact is the part of that line over
    // the pad where depth(s) > 0, centred at its midpoint, where the depth is its mean.
    if (std::hypot(a.x(), a.y()) <= 1e-9) return;  // an end face on the pad is not modelled
    const double cos_m = std::sqrt(std::max(0.0, 1 - a.z() * a.z()));
    const double along_m = radius_m * a.z() / cos_m;
    const Eigen::Vector3d line_c = axis_c + along_m * a;  // xy: the contact line's trace
    if (!ClipAxis(line_c.y(), a.y(), half_y_m, s0, s1) ||
        !ClipAxis(line_c.x(), a.x(), half_x_m, s0, s1))
      return;
    const double depth0_m = radius_m * cos_m - axis_c.z();
    if (std::abs(a.z()) > 1e-12) {
      const double s_zero = depth0_m / a.z();
      if (a.z() > 0) {
        s1 = std::min(s1, s_zero);
      } else {
        s0 = std::max(s0, s_zero);
      }
      if (!(s0 < s1)) return;
    }
    const double s_mid = 0.5 * (s0 + s1);
    penetration_m = depth0_m - s_mid * a.z();
    const Eigen::Vector3d q = line_c + s_mid * a;
    point_S = Eigen::Vector3d(q.x(), q.y(), 0);
    normal_S = Eigen::Vector3d::UnitZ();
    tx_S = Eigen::Vector3d::UnitX();
    c.x_m = q.x() + x0_m;
    c.y_m = q.y() + y0_m;
    c.orientation_rad = FoldAxis(std::atan2(a.y(), a.x()));
    c.line_length_m = std::hypot(a.x(), a.y()) * (s1 - s0);
  } else {
    if (!ClipAxis(axis_c.y(), a.y(), half_y_m, s0, s1) || std::abs(a.y()) < 1e-9) return;
    const double rho_m = fingertip_radius_m_;
    const Eigen::Vector3d q = axis_c + 0.5 * (s0 + s1) * a;
    const double u = q.x(), w = q.z() + rho_m;  // from the fingertip's axis
    penetration_m = radius_m + rho_m - std::hypot(u, w);
    const double alpha = std::atan2(u, w);
    point_S = Eigen::Vector3d(rho_m * std::sin(alpha), q.y(), rho_m * std::cos(alpha) - rho_m);
    normal_S = Eigen::Vector3d(std::sin(alpha), 0, std::cos(alpha));
    tx_S = Eigen::Vector3d(std::cos(alpha), 0, -std::sin(alpha));
    c.x_m = x0_m + rho_m * alpha;
    c.y_m = q.y() + y0_m;
    c.orientation_rad = FoldAxis(std::atan2(a.y(), a.dot(tx_S)));
    c.line_length_m = std::abs(a.y()) * (s1 - s0);
  }
  if (!(penetration_m > 0)) {
    c = PlantContactTruth{};
    return;
  }
  c.in_contact = true;
  c.penetration_m = penetration_m;
  c.normal_force_n = object_ == PlantObjectShape::kPrism ? faces_[finger].force_n
                                                         : normal_stiffness_n_m_ * penetration_m;
  if (object_ == PlantObjectShape::kCup) {
    c.wall_deflection_m = c.normal_force_n / p_.cup_wall_stiffness_n_m;
    crushed_ = crushed_ || c.wall_deflection_m > p_.cup_crush_deflection_m;
  }
  c.position_W = X_WS_now * point_S;
  c.normal_W = X_WS_now.linear() * normal_S;
  tangent_x_W_[finger] = X_WS_now.linear() * tx_S;
  tangent_y_W_[finger] = X_WS_now.linear() * ty_S;
  const Eigen::Vector2d xy(c.x_m, c.y_m);
  sensor_velocity_m_s_[finger] =
      was_in_contact ? Eigen::Vector2d((xy - last_xy) / dt_s_) : Eigen::Vector2d::Zero();
  last_xy_m_[finger] = xy;
}

double PlantModel::CapacityN() const {
  if (!contacts_[kLeft].in_contact || !contacts_[kRight].in_contact) return 0;
  return p_.friction_coefficient *
         (contacts_[kLeft].normal_force_n + contacts_[kRight].normal_force_n);
}

void PlantModel::UpdateFriction(double tool_v_z_m_s) {
  std::array<Eigen::Vector3d, 2> friction_W{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const double weight_n = mass_kg_ * p_.gravity_m_s2;
  const double capacity_n = CapacityN();
  // Lift-off: the tool moves up while the grasp's friction cone can carry the weight.
  if (state_ == PlantObjectState::kOnMount && tool_v_z_m_s > 0 && capacity_n >= weight_n &&
      capacity_n > 0) {
    state_ = PlantObjectState::kHeld;
    X_TO_ = X_WT().inverse() * X_WO_;
  }
  if (state_ == PlantObjectState::kHeld && capacity_n < weight_n) {
    state_ = PlantObjectState::kSliding;
    slide_velocity_m_s_ = 0;
  }
  if (state_ == PlantObjectState::kSliding) {
    slide_velocity_m_s_ += (capacity_n / mass_kg_ - p_.gravity_m_s2) * dt_s_;
    if (slide_velocity_m_s_ >= 0) {  // friction stopped it
      slide_velocity_m_s_ = 0;
      if (capacity_n >= weight_n) state_ = PlantObjectState::kHeld;
    }
  }

  for (int f = 0; f < 2; ++f) {
    PlantContactTruth& c = contacts_[f];
    Anchor& anchor = anchors_[f];
    if (!c.in_contact || state_ != PlantObjectState::kOnMount) anchor.set = false;
    if (!c.in_contact) continue;
    const Eigen::Vector3d n = c.normal_W;
    const double cone_n = p_.friction_coefficient * c.normal_force_n;
    Eigen::Vector3d f_t = Eigen::Vector3d::Zero();
    if (state_ == PlantObjectState::kOnMount) {
      if (!anchor.set) {
        anchor.set = true;
        anchor.finger_point_T = X_WT().inverse() * c.position_W;
        anchor.object_point_O = X_WO_.inverse() * c.position_W;
      }
      Eigen::Vector3d stretch = X_WT() * anchor.finger_point_T - X_WO_ * anchor.object_point_O;
      stretch -= n * n.dot(stretch);
      f_t = p_.tangential_stiffness_n_m * stretch;  // the finger drags the object along
      if (f_t.norm() > cone_n) {
        c.slipping = true;
        f_t *= cone_n / f_t.norm();
        // The object's anchor moves so that the spring stays on the cone.
        const Eigen::Vector3d object_point_W =
            X_WT() * anchor.finger_point_T - f_t / p_.tangential_stiffness_n_m;
        anchor.object_point_O = X_WO_.inverse() * object_point_W;
      }
    } else {
      // Held: the fingers carry the weight in proportion to their normal forces;
      // sliding: kinetic friction on the cone. Up along z of W, in the tangent plane.
      Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - n * n.z();
      if (up.norm() > 1e-12) up.normalize();
      const double share =
          capacity_n > 0 ? p_.friction_coefficient * c.normal_force_n / capacity_n : 0;
      const double load_n = state_ == PlantObjectState::kHeld ? weight_n * share : cone_n;
      f_t = load_n * up;
      c.slipping = state_ == PlantObjectState::kSliding;
    }
    friction_W[f] = f_t;
    c.force_W = c.normal_force_n * n + f_t;
    // The object's load on the sensor is the reaction, −f_t.
    sensor_shear_n_[f] = Eigen::Vector2d(-f_t.dot(tangent_x_W_[f]), -f_t.dot(tangent_y_W_[f]));
  }
  for (int f = 0; f < 2; ++f) {
    if (!contacts_[f].in_contact) sensor_shear_n_[f].setZero();
    if (!contacts_[f].in_contact) sensor_velocity_m_s_[f].setZero();
  }
}

void PlantModel::UpdateWrench() {
  const Eigen::Vector3d p_WM(p_.mount_x_m, p_.mount_y_m, 0);
  const Eigen::Vector3d com_rest_W(p_.mount_x_m, p_.mount_y_m, 0.5 * p_.object_height_m);
  const double rest_mass_kg = rest_mass_kg_;
  const Eigen::Vector3d g_W(0, 0, -p_.gravity_m_s2);
  // Wrench of the object on the mount, about M.
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero(), torque_n_m = Eigen::Vector3d::Zero();
  if (state_ == PlantObjectState::kOnMount) {
    for (const PlantContactTruth& c : contacts_) {
      if (!c.in_contact) continue;
      force_n += c.force_W;
      torque_n_m += (c.position_W - p_WM).cross(c.force_W);
    }
    force_n += mass_kg_ * g_W;
    torque_n_m += (X_WO_.translation() - p_WM).cross(mass_kg_ * g_W);
  }
  // Tare: less the resting object's weight.
  ft_force_n_ = force_n - rest_mass_kg * g_W;
  ft_torque_n_m_ = torque_n_m - (com_rest_W - p_WM).cross(rest_mass_kg * g_W);
}

void PlantModel::Publish() {
  truth_.time_s = time_s_;
  truth_.X_WT = Pose3::FromIsometry(X_WT());
  truth_.X_WO = Pose3::FromIsometry(X_WO_);
  truth_.opening_m = opening_m_;
  truth_.object_state = state_;
  truth_.object_mass_kg = mass_kg_;
  truth_.crushed = crushed_;
  truth_.contacts = contacts_;
  truth_.ft_force_n = ft_force_n_;
  truth_.ft_torque_n_m = ft_torque_n_m_;
}

}  // namespace vtp
