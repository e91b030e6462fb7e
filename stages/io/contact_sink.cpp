#include "stages/io/contact_sink.h"

#include <cmath>
#include <cstdio>

namespace vtp {

namespace {

const char* KindName(TactileEvent::Kind k) {
  switch (k) {
    case TactileEvent::Kind::kContactMade:
      return "contact_made";
    case TactileEvent::Kind::kContactBroken:
      return "contact_broken";
    case TactileEvent::Kind::kSlipStarted:
      return "slip_started";
    case TactileEvent::Kind::kSlipEnded:
      return "slip_ended";
    case TactileEvent::Kind::kOver:
      return "over";
  }
  return "?";
}

/// "TOUCH|SLIP" style names of the flag bits.
void FlagNames(std::uint32_t flags, char* out, std::size_t size) {
  static constexpr struct {
    std::uint32_t bit;
    const char* name;
  } kNames[] = {{kFlagSearch, "SEARCH"},
                {kFlagMove, "MOVE"},
                {kFlagTouch, "TOUCH"},
                {kFlagSlip, "SLIP"},
                {kFlagOver, "OVER"}};
  std::size_t used = 0;
  out[0] = '\0';
  for (const auto& n : kNames) {
    if ((flags & n.bit) == 0) continue;
    const int w = std::snprintf(out + used, size - used, "%s%s", used ? "|" : "", n.name);
    if (w < 0 || static_cast<std::size_t>(w) >= size - used) break;
    used += static_cast<std::size_t>(w);
  }
  if (used == 0) std::snprintf(out, size, "-");
}

}  // namespace

void ContactSink::Add(const void* data, std::size_t n) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    hash_ ^= bytes[i];
    hash_ *= 0x100000001b3ULL;
  }
}

void ContactSink::OnContacts(const Message<ContactSet>& m) {
  const ContactSet& s = m.payload;
  if (s.count < 0 || s.count > ContactSet::kMaxContacts) {
    CountBadInput();
    return;
  }
  ++contact_sets_;
  contacts_ += static_cast<std::uint64_t>(s.count);
  if (s.count > 0) ++sets_with_contact_;
  Add(&m.seq, sizeof m.seq);
  Add(&m.stamp_ns, sizeof m.stamp_ns);
  Add(&m.origin_ns, sizeof m.origin_ns);
  Add(&s.sensor_id, sizeof s.sensor_id);
  Add(&s.count, sizeof s.count);
  for (int k = 0; k < s.count; ++k) {
    const ContactSet::Contact& c = s.contacts[static_cast<std::size_t>(k)];
    const double fields[] = {c.x_m,          c.y_m,       c.force_n,          c.orientation_rad,
                             c.eccentricity, c.area_m2,   c.peak_pressure_pa, c.phi_rad,
                             c.shear_x_m,    c.shear_y_m, c.velocity_x_m_s,   c.velocity_y_m_s};
    Add(&c.id, sizeof c.id);
    Add(&c.taxels, sizeof c.taxels);
    Add(fields, sizeof fields);
  }
  if (p_.print_every <= 0 || contact_sets_ % static_cast<std::uint64_t>(p_.print_every) != 0)
    return;
  double force = 0;
  for (int k = 0; k < s.count; ++k) force += s.contacts[static_cast<std::size_t>(k)].force_n;
  char flags[48];
  FlagNames(flags_, flags, sizeof flags);
  std::printf("%s: set %llu  %d contact%s  force %.3f N  flags %s", name().c_str(),
              static_cast<unsigned long long>(m.seq), s.count, s.count == 1 ? "" : "s", force,
              flags);
  for (int k = 0; k < s.count; ++k) {
    const ContactSet::Contact& c = s.contacts[static_cast<std::size_t>(k)];
    std::printf("  [#%d %.3f N at (%.2f, %.2f) mm, v %.1f mm/s]", c.id, c.force_n, c.x_m * 1e3,
                c.y_m * 1e3, std::hypot(c.velocity_x_m_s, c.velocity_y_m_s) * 1e3);
  }
  std::printf("\n");
}

void ContactSink::OnEvent(const Message<TactileEvent>& m) {
  const TactileEvent& e = m.payload;
  ++events_;
  if (e.kind == TactileEvent::Kind::kSlipStarted) ++slip_starts_;
  flags_ = e.flags;
  const auto kind = static_cast<std::uint8_t>(e.kind);
  Add(&m.seq, sizeof m.seq);
  Add(&m.stamp_ns, sizeof m.stamp_ns);
  Add(&m.origin_ns, sizeof m.origin_ns);
  Add(&e.sensor_id, sizeof e.sensor_id);
  Add(&kind, sizeof kind);
  Add(&e.contact_id, sizeof e.contact_id);
  Add(&e.flags, sizeof e.flags);
  Add(&e.force_n, sizeof e.force_n);
  if (p_.print_every <= 0) return;
  char flags[48];
  FlagNames(e.flags, flags, sizeof flags);
  std::printf("%s: event %s  contact %d  force %.3f N  flags %s  t %.4f s\n", name().c_str(),
              KindName(e.kind), e.contact_id, e.force_n, flags,
              static_cast<double>(m.origin_ns) * 1e-9);
}

void ContactSink::Process() {
  // One message from each input that has one: both queues keep moving.
  if (events.Read(event_)) OnEvent(event_);
  if (contacts.Read(set_)) OnContacts(set_);
}

}  // namespace vtp
