#include "schemas/plant_convert.h"

#include "schemas/convert_checks.h"
#include "schemas/vector_convert.h"
#include "schemas/vision_convert.h"

namespace vtp {

using convert::CheckFinite;
using convert::CheckFiniteFields;
using convert::EntryField;
using convert::Reject;
using convert::SetVector;
using convert::ToEigen;

namespace {

static_assert(static_cast<int>(PlantObjectState::kOnMount) == v1::PLANT_OBJECT_STATE_ON_MOUNT);
static_assert(static_cast<int>(PlantObjectState::kHeld) == v1::PLANT_OBJECT_STATE_HELD);
static_assert(static_cast<int>(PlantObjectState::kSliding) == v1::PLANT_OBJECT_STATE_SLIDING);

void ToProto(const PlantContactTruth& in, v1::PlantTruth::Contact* out) {
  out->set_in_contact(in.in_contact);
  out->set_penetration_m(in.penetration_m);
  out->set_normal_force_n(in.normal_force_n);
  out->set_x_m(in.x_m);
  out->set_y_m(in.y_m);
  out->set_orientation_rad(in.orientation_rad);
  out->set_line_length_m(in.line_length_m);
  out->set_area_m2(in.area_m2);
  out->set_slipping(in.slipping);
  out->set_wall_deflection_m(in.wall_deflection_m);
  SetVector(in.position_W, out->mutable_position_w_m());
  SetVector(in.normal_W, out->mutable_normal_w());
  SetVector(in.force_W, out->mutable_force_w_n());
}

bool CheckContact(const v1::PlantTruth::Contact& c, int i, std::string* why) {
  constexpr std::string_view kList = "PlantTruth.contacts";
  if (!CheckFiniteFields({{"penetration_m", c.penetration_m()},
                          {"normal_force_n", c.normal_force_n()},
                          {"x_m", c.x_m()},
                          {"y_m", c.y_m()},
                          {"orientation_rad", c.orientation_rad()},
                          {"line_length_m", c.line_length_m()},
                          {"area_m2", c.area_m2()},
                          {"wall_deflection_m", c.wall_deflection_m()}},
                         kList, i, why)) {
    return false;
  }
  if (!ToEigen(c.position_w_m()).allFinite()) {
    return Reject(why, EntryField(kList, i, "position_w_m"), "not finite");
  }
  if (!ToEigen(c.normal_w()).allFinite()) {
    return Reject(why, EntryField(kList, i, "normal_w"), "not finite");
  }
  if (!ToEigen(c.force_w_n()).allFinite()) {
    return Reject(why, EntryField(kList, i, "force_w_n"), "not finite");
  }
  return true;
}

PlantContactTruth FromProto(const v1::PlantTruth::Contact& in) {
  PlantContactTruth c;
  c.in_contact = in.in_contact();
  c.penetration_m = in.penetration_m();
  c.normal_force_n = in.normal_force_n();
  c.x_m = in.x_m();
  c.y_m = in.y_m();
  c.orientation_rad = in.orientation_rad();
  c.line_length_m = in.line_length_m();
  c.area_m2 = in.area_m2();
  c.slipping = in.slipping();
  c.wall_deflection_m = in.wall_deflection_m();
  c.position_W = ToEigen(in.position_w_m());
  c.normal_W = ToEigen(in.normal_w());
  c.force_W = ToEigen(in.force_w_n());
  return c;
}

}  // namespace

void ToProto(const PlantCommand& in, v1::PlantCommand* out) {
  out->set_v_gripper_m_s(in.v_gripper_m_s);
}

bool FromProto(const v1::PlantCommand& in, PlantCommand* out, std::string* why) {
  if (!CheckFinite(in.v_gripper_m_s(), "PlantCommand.v_gripper_m_s", why)) return false;
  out->v_gripper_m_s = in.v_gripper_m_s();
  return true;
}

void ToProto(const PlantTruth& in, v1::PlantTruth* out) {
  out->set_time_s(in.time_s);
  ToProto(in.X_WT, out->mutable_x_wt());
  ToProto(in.X_WO, out->mutable_x_wo());
  out->set_opening_m(in.opening_m);
  out->set_object_state(static_cast<v1::PlantObjectState>(in.object_state));
  out->set_object_mass_kg(in.object_mass_kg);
  out->set_crushed(in.crushed);
  auto* contacts = out->mutable_contacts();
  contacts->Clear();
  for (const PlantContactTruth& c : in.contacts) ToProto(c, contacts->Add());
  SetVector(in.ft_force_n, out->mutable_ft_force_n());
  SetVector(in.ft_torque_n_m, out->mutable_ft_torque_n_m());
}

bool FromProto(const v1::PlantTruth& in, PlantTruth* out, std::string* why) {
  Pose3 X_WT, X_WO;
  if (!CheckFinite(in.time_s(), "PlantTruth.time_s", why) ||
      !FromProto(in.x_wt(), &X_WT, why, "PlantTruth.x_wt") ||
      !FromProto(in.x_wo(), &X_WO, why, "PlantTruth.x_wo") ||
      !CheckFinite(in.opening_m(), "PlantTruth.opening_m", why) ||
      !CheckFinite(in.object_mass_kg(), "PlantTruth.object_mass_kg", why)) {
    return false;
  }
  if (!v1::PlantObjectState_IsValid(in.object_state())) {
    return Reject(why, "PlantTruth.object_state",
                  "unknown value " + std::to_string(in.object_state()));
  }
  if (in.contacts_size() != 2) {
    return Reject(why, "PlantTruth.contacts",
                  std::to_string(in.contacts_size()) + " entries, must have 2 (left, right)");
  }
  for (int i = 0; i < 2; ++i) {
    if (!CheckContact(in.contacts(i), i, why)) return false;
  }
  const Eigen::Vector3d ft_force = ToEigen(in.ft_force_n());
  const Eigen::Vector3d ft_torque = ToEigen(in.ft_torque_n_m());
  if (!ft_force.allFinite()) return Reject(why, "PlantTruth.ft_force_n", "not finite");
  if (!ft_torque.allFinite()) return Reject(why, "PlantTruth.ft_torque_n_m", "not finite");
  out->time_s = in.time_s();
  out->X_WT = X_WT;
  out->X_WO = X_WO;
  out->opening_m = in.opening_m();
  out->object_state = static_cast<PlantObjectState>(in.object_state());
  out->object_mass_kg = in.object_mass_kg();
  out->crushed = in.crushed();
  out->contacts = {FromProto(in.contacts(0)), FromProto(in.contacts(1))};
  out->ft_force_n = ft_force;
  out->ft_torque_n_m = ft_torque;
  return true;
}

}  // namespace vtp
