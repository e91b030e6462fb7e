#include "schemas/tactile_convert.h"

#include <algorithm>
#include <cstdint>

#include "schemas/convert_checks.h"

namespace vtp {

using convert::CheckCount;
using convert::CheckFinite;
using convert::Reject;

namespace {

// The wire enums carry the in-process values unchanged.
static_assert(static_cast<int>(TactileUnit::kRawCounts) == v1::TACTILE_UNIT_RAW_COUNTS);
static_assert(static_cast<int>(TactileUnit::kPressurePa) == v1::TACTILE_UNIT_PRESSURE_PA);
static_assert(static_cast<int>(TactileLayout::kFlat) == v1::TACTILE_LAYOUT_FLAT);
static_assert(static_cast<int>(TactileLayout::kCylinder) == v1::TACTILE_LAYOUT_CYLINDER);
static_assert(static_cast<int>(TactileEvent::Kind::kContactMade) ==
              v1::TactileEvent::KIND_CONTACT_MADE);
static_assert(static_cast<int>(TactileEvent::Kind::kContactBroken) ==
              v1::TactileEvent::KIND_CONTACT_BROKEN);
static_assert(static_cast<int>(TactileEvent::Kind::kSlipStarted) ==
              v1::TactileEvent::KIND_SLIP_STARTED);
static_assert(static_cast<int>(TactileEvent::Kind::kSlipEnded) ==
              v1::TactileEvent::KIND_SLIP_ENDED);
static_assert(static_cast<int>(TactileEvent::Kind::kOver) == v1::TactileEvent::KIND_OVER);
constexpr bool SameBit(std::uint32_t a, int b) { return a == static_cast<std::uint32_t>(b); }
static_assert(SameBit(kFlagSearch, v1::TACTILE_FLAG_SEARCH) &&
              SameBit(kFlagMove, v1::TACTILE_FLAG_MOVE) &&
              SameBit(kFlagTouch, v1::TACTILE_FLAG_TOUCH) &&
              SameBit(kFlagSlip, v1::TACTILE_FLAG_SLIP) &&
              SameBit(kFlagOver, v1::TACTILE_FLAG_OVER));

constexpr std::uint32_t kAllFlags = kFlagSearch | kFlagMove | kFlagTouch | kFlagSlip | kFlagOver;

// Count of a fixed array as a producer may have set it, clamped to what the array holds.
int Clamped(std::int64_t count, int capacity) {
  return static_cast<int>(std::clamp<std::int64_t>(count, 0, capacity));
}

bool CheckContact(const v1::ContactSet::Contact& c, std::string* why) {
  const char* where = "ContactSet.contacts";
  for (const double v : {c.x_m(), c.y_m(), c.force_n(), c.orientation_rad(), c.eccentricity(),
                         c.area_m2(), c.peak_pressure_pa(), c.phi_rad(), c.shear_x_m(),
                         c.shear_y_m(), c.velocity_x_m_s(), c.velocity_y_m_s()}) {
    if (!CheckFinite(v, where, why)) return false;
  }
  if (c.taxels() < 0) return Reject(why, where, "taxels " + std::to_string(c.taxels()) + " < 0");
  return true;
}

bool CheckTruth(const v1::ContactTruth::Contact& c, std::string* why) {
  for (const double v : {c.x_m(), c.y_m(), c.force_n(), c.orientation_rad(), c.area_m2(),
                         c.shear_x_n(), c.shear_y_n(), c.velocity_x_m_s(), c.velocity_y_m_s()}) {
    if (!CheckFinite(v, "ContactTruth.contacts", why)) return false;
  }
  return true;
}

}  // namespace

void ToProto(const TactileFrame& in, v1::TactileFrame* out) {
  out->set_sensor_id(in.sensor_id);
  out->set_rows(in.rows);
  out->set_cols(in.cols);
  out->set_pitch_m(in.pitch_m);
  out->set_unit(static_cast<v1::TactileUnit>(in.unit));
  out->set_layout(static_cast<v1::TactileLayout>(in.layout));
  out->set_radius_m(in.radius_m);
  const int n = Clamped(static_cast<std::int64_t>(in.rows) * in.cols, kMaxTaxels);
  out->mutable_values()->Assign(in.values.begin(), in.values.begin() + n);
}

bool FromProto(const v1::TactileFrame& in, TactileFrame* out, std::string* why) {
  if (in.rows() < 0 || in.cols() < 0) {
    return Reject(why, "TactileFrame",
                  "negative size " + std::to_string(in.rows()) + "x" + std::to_string(in.cols()));
  }
  const std::int64_t n = static_cast<std::int64_t>(in.rows()) * in.cols();
  if (n > kMaxTaxels) {
    return Reject(why, "TactileFrame",
                  std::to_string(in.rows()) + "x" + std::to_string(in.cols()) + " = " +
                      std::to_string(n) + " taxels, at most " + std::to_string(kMaxTaxels));
  }
  if (in.values_size() != n) {
    return Reject(why, "TactileFrame.values",
                  std::to_string(in.values_size()) + " values for " + std::to_string(in.rows()) +
                      "x" + std::to_string(in.cols()) + " taxels");
  }
  if (!v1::TactileUnit_IsValid(in.unit())) {
    return Reject(why, "TactileFrame.unit", "unknown value " + std::to_string(in.unit()));
  }
  if (!v1::TactileLayout_IsValid(in.layout())) {
    return Reject(why, "TactileFrame.layout", "unknown value " + std::to_string(in.layout()));
  }
  if (!CheckFinite(in.pitch_m(), "TactileFrame.pitch_m", why) ||
      !CheckFinite(in.radius_m(), "TactileFrame.radius_m", why)) {
    return false;
  }
  if (in.pitch_m() < 0 || in.radius_m() < 0) {
    return Reject(why, "TactileFrame", "pitch_m and radius_m must be >= 0");
  }
  out->sensor_id = in.sensor_id();
  out->rows = in.rows();
  out->cols = in.cols();
  out->pitch_m = in.pitch_m();
  out->unit = static_cast<TactileUnit>(in.unit());
  out->layout = static_cast<TactileLayout>(in.layout());
  out->radius_m = in.radius_m();
  const auto end = std::copy(in.values().begin(), in.values().end(), out->values.begin());
  std::fill(end, out->values.end(), 0.0f);
  return true;
}

void ToProto(const ContactSet& in, v1::ContactSet* out) {
  out->set_sensor_id(in.sensor_id);
  auto* contacts = out->mutable_contacts();
  contacts->Clear();
  const int n = Clamped(in.count, ContactSet::kMaxContacts);
  for (int i = 0; i < n; ++i) {
    const ContactSet::Contact& c = in.contacts[static_cast<std::size_t>(i)];
    v1::ContactSet::Contact* p = contacts->Add();
    p->set_id(c.id);
    p->set_x_m(c.x_m);
    p->set_y_m(c.y_m);
    p->set_force_n(c.force_n);
    p->set_orientation_rad(c.orientation_rad);
    p->set_eccentricity(c.eccentricity);
    p->set_area_m2(c.area_m2);
    p->set_peak_pressure_pa(c.peak_pressure_pa);
    p->set_phi_rad(c.phi_rad);
    p->set_taxels(c.taxels);
    p->set_shear_x_m(c.shear_x_m);
    p->set_shear_y_m(c.shear_y_m);
    p->set_velocity_x_m_s(c.velocity_x_m_s);
    p->set_velocity_y_m_s(c.velocity_y_m_s);
  }
}

bool FromProto(const v1::ContactSet& in, ContactSet* out, std::string* why) {
  if (!CheckCount(in.contacts_size(), ContactSet::kMaxContacts, "ContactSet.contacts", why)) {
    return false;
  }
  for (const auto& c : in.contacts()) {
    if (!CheckContact(c, why)) return false;
  }
  out->sensor_id = in.sensor_id();
  out->count = in.contacts_size();
  for (int i = 0; i < ContactSet::kMaxContacts; ++i) {
    ContactSet::Contact& c = out->contacts[static_cast<std::size_t>(i)];
    if (i >= in.contacts_size()) {
      c = ContactSet::Contact{};
      continue;
    }
    const v1::ContactSet::Contact& p = in.contacts(i);
    c.id = p.id();
    c.x_m = p.x_m();
    c.y_m = p.y_m();
    c.force_n = p.force_n();
    c.orientation_rad = p.orientation_rad();
    c.eccentricity = p.eccentricity();
    c.area_m2 = p.area_m2();
    c.peak_pressure_pa = p.peak_pressure_pa();
    c.phi_rad = p.phi_rad();
    c.taxels = p.taxels();
    c.shear_x_m = p.shear_x_m();
    c.shear_y_m = p.shear_y_m();
    c.velocity_x_m_s = p.velocity_x_m_s();
    c.velocity_y_m_s = p.velocity_y_m_s();
  }
  return true;
}

void ToProto(const ContactTruth& in, v1::ContactTruth* out) {
  auto* contacts = out->mutable_contacts();
  contacts->Clear();
  const int n = Clamped(in.count, ContactTruth::kMaxContacts);
  for (int i = 0; i < n; ++i) {
    const ContactTruth::Contact& c = in.contacts[static_cast<std::size_t>(i)];
    v1::ContactTruth::Contact* p = contacts->Add();
    p->set_x_m(c.x_m);
    p->set_y_m(c.y_m);
    p->set_force_n(c.force_n);
    p->set_orientation_rad(c.orientation_rad);
    p->set_area_m2(c.area_m2);
    p->set_slipping(c.slipping);
    p->set_id(c.id);
    p->set_shear_x_n(c.shear_x_n);
    p->set_shear_y_n(c.shear_y_n);
    p->set_velocity_x_m_s(c.velocity_x_m_s);
    p->set_velocity_y_m_s(c.velocity_y_m_s);
  }
}

bool FromProto(const v1::ContactTruth& in, ContactTruth* out, std::string* why) {
  if (!CheckCount(in.contacts_size(), ContactTruth::kMaxContacts, "ContactTruth.contacts", why)) {
    return false;
  }
  for (const auto& c : in.contacts()) {
    if (!CheckTruth(c, why)) return false;
  }
  out->count = in.contacts_size();
  for (int i = 0; i < ContactTruth::kMaxContacts; ++i) {
    ContactTruth::Contact& c = out->contacts[static_cast<std::size_t>(i)];
    if (i >= in.contacts_size()) {
      c = ContactTruth::Contact{};
      continue;
    }
    const v1::ContactTruth::Contact& p = in.contacts(i);
    c.x_m = p.x_m();
    c.y_m = p.y_m();
    c.force_n = p.force_n();
    c.orientation_rad = p.orientation_rad();
    c.area_m2 = p.area_m2();
    c.slipping = p.slipping();
    c.id = p.id();
    c.shear_x_n = p.shear_x_n();
    c.shear_y_n = p.shear_y_n();
    c.velocity_x_m_s = p.velocity_x_m_s();
    c.velocity_y_m_s = p.velocity_y_m_s();
  }
  return true;
}

void ToProto(const TactileEvent& in, v1::TactileEvent* out) {
  out->set_sensor_id(in.sensor_id);
  out->set_kind(static_cast<v1::TactileEvent::Kind>(in.kind));
  out->set_contact_id(in.contact_id);
  out->set_flags(in.flags);
  out->set_force_n(in.force_n);
}

bool FromProto(const v1::TactileEvent& in, TactileEvent* out, std::string* why) {
  if (!v1::TactileEvent::Kind_IsValid(in.kind())) {
    return Reject(why, "TactileEvent.kind", "unknown value " + std::to_string(in.kind()));
  }
  if ((in.flags() & ~kAllFlags) != 0) {
    return Reject(why, "TactileEvent.flags",
                  "unknown bits in " + std::to_string(in.flags()) + " (defined: 0..4)");
  }
  if (!CheckFinite(in.force_n(), "TactileEvent.force_n", why)) return false;
  out->sensor_id = in.sensor_id();
  out->kind = static_cast<TactileEvent::Kind>(in.kind());
  out->contact_id = in.contact_id();
  out->flags = in.flags();
  out->force_n = in.force_n();
  return true;
}

}  // namespace vtp
