#include "stages/tactile/optical_contacts.h"

#include <algorithm>
#include <cmath>

#include "pipeline/params.h"

namespace vtp {

OpticalContactBuilder::OpticalContactBuilder(const OpticalContactsParams& p)
    : p_((ValidateParams(p), p)), layout_(p_.sensor) {}

void OpticalContactBuilder::Update(const OpticalForces& in, ContactSet& out,
                                   OpticalContactEventBuffer& events) {
  out.sensor_id = in.sensor_id;
  out.count = 0;
  double force = 0, x = 0, y = 0, sx = 0, sy = 0, vx = 0, vy = 0, best = -1;
  int elements = 0, largest = -1;
  const int n = std::min<int>(in.count, layout_.count());
  for (int i = 0; i < n; ++i) {
    const OpticalForces::Element& e = in.elements[static_cast<std::size_t>(i)];
    const double f = e.force_n.z();
    if (!std::isfinite(f) || f < p_.min_element_force_n) continue;
    ++elements;
    force += f;
    x += f * e.centroid_x_px;
    y += f * e.centroid_y_px;
    sx += f * e.displacement_x_m;
    sy += f * e.displacement_y_m;
    vx += f * e.velocity_x_m_s;
    vy += f * e.velocity_y_m_s;
    if (f > best) {
      best = f;
      largest = i;
    }
  }
  const bool contact = elements > 0;
  if (contact) {
    const double phi = std::acos(std::clamp(layout_.normal_S(largest).z(), -1.0, 1.0));
    ContactSet::Contact& c = out.contacts[0];
    c = ContactSet::Contact{};
    c.id = 0;
    c.force_n = force;
    c.x_m = p_.sensor.pixel_size_m * x / force;
    c.y_m = p_.sensor.pixel_size_m * y / force;
    c.shear_x_m = sx / force;
    c.shear_y_m = sy / force;
    c.velocity_x_m_s = vx / force;
    c.velocity_y_m_s = vy / force;
    c.phi_rad = phi;
    c.taxels = elements;
    out.count = 1;
  }
  events.Clear();
  const auto add = [&](TactileEvent::Kind kind) {
    TactileEvent e{};
    e.sensor_id = in.sensor_id;
    e.kind = kind;
    e.flags = in.flags;
    e.force_n = force;
    events.Add(e);
  };
  if (contact && !last_contact_) add(TactileEvent::Kind::kContactMade);
  if ((in.flags & kFlagSlip) && !(last_flags_ & kFlagSlip)) add(TactileEvent::Kind::kSlipStarted);
  if (!(in.flags & kFlagSlip) && (last_flags_ & kFlagSlip)) add(TactileEvent::Kind::kSlipEnded);
  if ((in.flags & kFlagOver) && !(last_flags_ & kFlagOver)) add(TactileEvent::Kind::kOver);
  if (!contact && last_contact_) add(TactileEvent::Kind::kContactBroken);
  last_flags_ = in.flags;
  last_contact_ = contact;
}

OpticalContacts::OpticalContacts(const Params& p) : builder_(p) {}

void OpticalContacts::Process() {
  while (forces.Read(in_)) {
    builder_.Update(in_.payload, out_, events_);
    contacts.Emit(out_, in_.origin_ns);
    for (const TactileEvent& e : events_.view()) events.Emit(e, in_.origin_ns);
  }
}

}  // namespace vtp
