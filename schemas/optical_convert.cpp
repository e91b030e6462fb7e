#include "schemas/optical_convert.h"

#include <algorithm>
#include <cstdint>

#include "schemas/convert_checks.h"
#include "schemas/vector_convert.h"

namespace vtp {

using convert::CheckCount;
using convert::CheckFinite;
using convert::CheckFiniteFields;
using convert::EntryField;
using convert::Reject;
using convert::SetVector;
using convert::ToEigen;

namespace {

static_assert(static_cast<int>(StiffnessClass::kUnknown) == v1::STIFFNESS_CLASS_UNKNOWN);
static_assert(static_cast<int>(StiffnessClass::kSoft) == v1::STIFFNESS_CLASS_SOFT);
static_assert(static_cast<int>(StiffnessClass::kHard) == v1::STIFFNESS_CLASS_HARD);
static_assert(static_cast<int>(OpticalTruth::Phase::kRest) == v1::OpticalTruth::PHASE_REST);
static_assert(static_cast<int>(OpticalTruth::Phase::kPress) == v1::OpticalTruth::PHASE_PRESS);
static_assert(static_cast<int>(OpticalTruth::Phase::kHold) == v1::OpticalTruth::PHASE_HOLD);
static_assert(static_cast<int>(OpticalTruth::Phase::kShear) == v1::OpticalTruth::PHASE_SHEAR);
static_assert(static_cast<int>(OpticalTruth::Phase::kSlip) == v1::OpticalTruth::PHASE_SLIP);
static_assert(static_cast<int>(OpticalTruth::Phase::kRelease) == v1::OpticalTruth::PHASE_RELEASE);

constexpr std::uint32_t kAllFlags = kFlagSearch | kFlagMove | kFlagTouch | kFlagSlip | kFlagOver;

bool CheckFlags(std::uint32_t flags, std::string_view where, std::string* why) {
  if ((flags & ~kAllFlags) == 0) return true;
  return Reject(why, where, "unknown bits in " + std::to_string(flags) + " (defined: 0..4)");
}

bool CheckElementIndex(int index, int count, std::string_view where, std::string* why) {
  if (index >= -1 && index < count) return true;
  return Reject(
      why, where,
      std::to_string(index) + ", must be -1 or below the " + std::to_string(count) + " elements");
}

bool CheckForceElement(const v1::OpticalForces::Element& e, int i, std::string* why) {
  constexpr std::string_view kList = "OpticalForces.elements";
  if (!CheckFiniteFields({{"integrated_grey_m2", e.integrated_grey_m2()},
                          {"linear_force_n", e.linear_force_n()},
                          {"centroid_x_px", e.centroid_x_px()},
                          {"centroid_y_px", e.centroid_y_px()},
                          {"displacement_x_px", e.displacement_x_px()},
                          {"displacement_y_px", e.displacement_y_px()},
                          {"displacement_x_m", e.displacement_x_m()},
                          {"displacement_y_m", e.displacement_y_m()},
                          {"velocity_x_m_s", e.velocity_x_m_s()},
                          {"velocity_y_m_s", e.velocity_y_m_s()}},
                         kList, i, why)) {
    return false;
  }
  if (!ToEigen(e.force_n()).allFinite()) {
    return Reject(why, EntryField(kList, i, "force_n"), "not finite");
  }
  if (e.contact_pixels() < 0) {
    return Reject(why, EntryField(kList, i, "contact_pixels"),
                  std::to_string(e.contact_pixels()) + ", must be >= 0");
  }
  return CheckFlags(e.flags(), EntryField(kList, i, "flags"), why);
}

bool CheckTruthElement(const v1::OpticalTruth::Element& e, int i, std::string* why) {
  constexpr std::string_view kList = "OpticalTruth.elements";
  if (!CheckFiniteFields({{"normal_n", e.normal_n()},
                          {"shear_x_n", e.shear_x_n()},
                          {"shear_y_n", e.shear_y_n()},
                          {"centre_x_px", e.centre_x_px()},
                          {"centre_y_px", e.centre_y_px()},
                          {"radius_px", e.radius_px()}},
                         kList, i, why)) {
    return false;
  }
  if (e.radius_px() < 0) {
    return Reject(why, EntryField(kList, i, "radius_px"),
                  std::to_string(e.radius_px()) + ", must be >= 0");
  }
  return true;
}

}  // namespace

void ToProto(const OpticalForces& in, v1::OpticalForces* out) {
  out->set_sensor_id(in.sensor_id);
  out->set_baseline_ready(in.baseline_ready);
  out->set_flags(in.flags);
  out->set_max_force_element(in.max_force_element);
  SetVector(in.repush_direction_S, out->mutable_repush_direction_s());
  out->set_total_normal_n(in.total_normal_n);
  out->set_stiffness(static_cast<v1::StiffnessClass>(in.stiffness));
  auto* elements = out->mutable_elements();
  elements->Clear();
  const int n = std::clamp(in.count, 0, kMaxOpticalElements);
  for (int i = 0; i < n; ++i) {
    const OpticalForces::Element& e = in.elements[static_cast<std::size_t>(i)];
    v1::OpticalForces::Element* p = elements->Add();
    p->set_integrated_grey_m2(e.integrated_grey);
    p->set_linear_force_n(e.linear_force_n);
    p->set_contact_pixels(e.contact_pixels);
    p->set_centroid_x_px(e.centroid_x_px);
    p->set_centroid_y_px(e.centroid_y_px);
    p->set_displacement_x_px(e.displacement_x_px);
    p->set_displacement_y_px(e.displacement_y_px);
    p->set_displacement_x_m(e.displacement_x_m);
    p->set_displacement_y_m(e.displacement_y_m);
    p->set_velocity_x_m_s(e.velocity_x_m_s);
    p->set_velocity_y_m_s(e.velocity_y_m_s);
    SetVector(e.force_n, p->mutable_force_n());
    p->set_flags(e.flags);
  }
}

bool FromProto(const v1::OpticalForces& in, OpticalForces* out, std::string* why) {
  const int n = in.elements_size();
  if (!CheckCount(n, kMaxOpticalElements, "OpticalForces.elements", why) ||
      !CheckFlags(in.flags(), "OpticalForces.flags", why) ||
      !CheckElementIndex(in.max_force_element(), n, "OpticalForces.max_force_element", why) ||
      !CheckFinite(in.total_normal_n(), "OpticalForces.total_normal_n", why)) {
    return false;
  }
  if (!ToEigen(in.repush_direction_s()).allFinite()) {
    return Reject(why, "OpticalForces.repush_direction_s", "not finite");
  }
  if (!v1::StiffnessClass_IsValid(in.stiffness())) {
    return Reject(why, "OpticalForces.stiffness",
                  "unknown value " + std::to_string(in.stiffness()));
  }
  for (int i = 0; i < n; ++i) {
    if (!CheckForceElement(in.elements(i), i, why)) return false;
  }
  out->sensor_id = in.sensor_id();
  out->count = n;
  out->baseline_ready = in.baseline_ready();
  out->flags = in.flags();
  out->max_force_element = in.max_force_element();
  out->repush_direction_S = ToEigen(in.repush_direction_s());
  out->total_normal_n = in.total_normal_n();
  out->stiffness = static_cast<StiffnessClass>(in.stiffness());
  for (int i = 0; i < kMaxOpticalElements; ++i) {
    OpticalForces::Element& e = out->elements[static_cast<std::size_t>(i)];
    if (i >= n) {
      e = OpticalForces::Element{};
      continue;
    }
    const v1::OpticalForces::Element& p = in.elements(i);
    e.integrated_grey = p.integrated_grey_m2();
    e.linear_force_n = p.linear_force_n();
    e.contact_pixels = p.contact_pixels();
    e.centroid_x_px = p.centroid_x_px();
    e.centroid_y_px = p.centroid_y_px();
    e.displacement_x_px = p.displacement_x_px();
    e.displacement_y_px = p.displacement_y_px();
    e.displacement_x_m = p.displacement_x_m();
    e.displacement_y_m = p.displacement_y_m();
    e.velocity_x_m_s = p.velocity_x_m_s();
    e.velocity_y_m_s = p.velocity_y_m_s();
    e.force_n = ToEigen(p.force_n());
    e.flags = p.flags();
  }
  return true;
}

void ToProto(const OpticalTruth& in, v1::OpticalTruth* out) {
  out->set_phase(static_cast<v1::OpticalTruth::Phase>(in.phase));
  out->set_max_force_element(in.max_force_element);
  auto* elements = out->mutable_elements();
  elements->Clear();
  const int n = std::clamp(in.count, 0, kMaxOpticalElements);
  for (int i = 0; i < n; ++i) {
    const OpticalTruth::Element& e = in.elements[static_cast<std::size_t>(i)];
    v1::OpticalTruth::Element* p = elements->Add();
    p->set_normal_n(e.normal_n);
    p->set_shear_x_n(e.shear_x_n);
    p->set_shear_y_n(e.shear_y_n);
    p->set_centre_x_px(e.centre_x_px);
    p->set_centre_y_px(e.centre_y_px);
    p->set_radius_px(e.radius_px);
    p->set_slipping(e.slipping);
  }
}

bool FromProto(const v1::OpticalTruth& in, OpticalTruth* out, std::string* why) {
  const int n = in.elements_size();
  if (!v1::OpticalTruth::Phase_IsValid(in.phase())) {
    return Reject(why, "OpticalTruth.phase", "unknown value " + std::to_string(in.phase()));
  }
  if (!CheckCount(n, kMaxOpticalElements, "OpticalTruth.elements", why) ||
      !CheckElementIndex(in.max_force_element(), n, "OpticalTruth.max_force_element", why)) {
    return false;
  }
  for (int i = 0; i < n; ++i) {
    if (!CheckTruthElement(in.elements(i), i, why)) return false;
  }
  out->phase = static_cast<OpticalTruth::Phase>(in.phase());
  out->count = n;
  out->max_force_element = in.max_force_element();
  for (int i = 0; i < kMaxOpticalElements; ++i) {
    OpticalTruth::Element& e = out->elements[static_cast<std::size_t>(i)];
    if (i >= n) {
      e = OpticalTruth::Element{};
      continue;
    }
    const v1::OpticalTruth::Element& p = in.elements(i);
    e.normal_n = p.normal_n();
    e.shear_x_n = p.shear_x_n();
    e.shear_y_n = p.shear_y_n();
    e.centre_x_px = p.centre_x_px();
    e.centre_y_px = p.centre_y_px();
    e.radius_px = p.radius_px();
    e.slipping = p.slipping();
  }
  return true;
}

}  // namespace vtp
