#include "wire/contact_set_wire.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>

namespace vtp::io {

using wire::DoubleFieldSize;
using wire::kFixed64;
using wire::kLength;
using wire::kVarint;
using wire::Tag;
using wire::VarintFieldSize;
using wire::WriteDoubleField;
using wire::WriteVarintField;

namespace {

// vtp.v1.ContactSet.Contact: int32 id = 1; doubles 2..9; int32 taxels = 10; doubles 11..14.
std::size_t ContactBodySize(const ContactSet::Contact& c) {
  return VarintFieldSize(static_cast<std::uint64_t>(static_cast<std::int64_t>(c.id))) +
         DoubleFieldSize(c.x_m) + DoubleFieldSize(c.y_m) + DoubleFieldSize(c.force_n) +
         DoubleFieldSize(c.orientation_rad) + DoubleFieldSize(c.eccentricity) +
         DoubleFieldSize(c.area_m2) + DoubleFieldSize(c.peak_pressure_pa) +
         DoubleFieldSize(c.phi_rad) +
         VarintFieldSize(static_cast<std::uint64_t>(static_cast<std::int64_t>(c.taxels))) +
         DoubleFieldSize(c.shear_x_m) + DoubleFieldSize(c.shear_y_m) +
         DoubleFieldSize(c.velocity_x_m_s) + DoubleFieldSize(c.velocity_y_m_s);
}

std::uint8_t* WriteContactBody(const ContactSet::Contact& c, std::uint8_t* p) {
  p = WriteVarintField(Tag(1, kVarint), static_cast<std::uint64_t>(static_cast<std::int64_t>(c.id)),
                       p);
  p = WriteDoubleField(Tag(2, kFixed64), c.x_m, p);
  p = WriteDoubleField(Tag(3, kFixed64), c.y_m, p);
  p = WriteDoubleField(Tag(4, kFixed64), c.force_n, p);
  p = WriteDoubleField(Tag(5, kFixed64), c.orientation_rad, p);
  p = WriteDoubleField(Tag(6, kFixed64), c.eccentricity, p);
  p = WriteDoubleField(Tag(7, kFixed64), c.area_m2, p);
  p = WriteDoubleField(Tag(8, kFixed64), c.peak_pressure_pa, p);
  p = WriteDoubleField(Tag(9, kFixed64), c.phi_rad, p);
  p = WriteVarintField(Tag(10, kVarint),
                       static_cast<std::uint64_t>(static_cast<std::int64_t>(c.taxels)), p);
  p = WriteDoubleField(Tag(11, kFixed64), c.shear_x_m, p);
  p = WriteDoubleField(Tag(12, kFixed64), c.shear_y_m, p);
  p = WriteDoubleField(Tag(13, kFixed64), c.velocity_x_m_s, p);
  return WriteDoubleField(Tag(14, kFixed64), c.velocity_y_m_s, p);
}

// Contact's double fields (wire kind fixed64) by field number.
using Contact = ContactSet::Contact;
constexpr std::array<double Contact::*, 15> kDoubleFields = {
    nullptr,                     // 0: no field
    nullptr,                     // 1: id, a varint
    &Contact::x_m,               // 2
    &Contact::y_m,               // 3
    &Contact::force_n,           // 4
    &Contact::orientation_rad,   // 5
    &Contact::eccentricity,      // 6
    &Contact::area_m2,           // 7
    &Contact::peak_pressure_pa,  // 8
    &Contact::phi_rad,           // 9
    nullptr,                     // 10: taxels, a varint
    &Contact::shear_x_m,         // 11
    &Contact::shear_y_m,         // 12
    &Contact::velocity_x_m_s,    // 13
    &Contact::velocity_y_m_s,    // 14
};

// Merges one Contact's bytes into `c` (which the caller reset to its defaults): first
// the fields in protobuf's order (what any protobuf serializer writes), then, from
// wherever that stops, field by field in any order.
bool DecodeContact(std::string_view body, ContactSet::Contact& c) {
  wire::Reader r(body);
  if (!r.TryVarint(Tag(1, kVarint), c.id)) return false;
  r.TryDouble(Tag(2, kFixed64), c.x_m);
  r.TryDouble(Tag(3, kFixed64), c.y_m);
  r.TryDouble(Tag(4, kFixed64), c.force_n);
  r.TryDouble(Tag(5, kFixed64), c.orientation_rad);
  r.TryDouble(Tag(6, kFixed64), c.eccentricity);
  r.TryDouble(Tag(7, kFixed64), c.area_m2);
  r.TryDouble(Tag(8, kFixed64), c.peak_pressure_pa);
  r.TryDouble(Tag(9, kFixed64), c.phi_rad);
  if (!r.TryVarint(Tag(10, kVarint), c.taxels)) return false;
  r.TryDouble(Tag(11, kFixed64), c.shear_x_m);
  r.TryDouble(Tag(12, kFixed64), c.shear_y_m);
  r.TryDouble(Tag(13, kFixed64), c.velocity_x_m_s);
  r.TryDouble(Tag(14, kFixed64), c.velocity_y_m_s);
  while (!r.done()) {
    std::uint32_t tag = 0;
    if (!r.ReadTag(tag)) return false;
    if ((tag & 7) == kFixed64) {
      const std::uint32_t field = tag >> 3;
      if (field < kDoubleFields.size() && kDoubleFields[field] != nullptr) {
        if (!r.ReadDouble(c.*kDoubleFields[field])) return false;
        continue;
      }
    } else if (tag == Tag(1, kVarint) || tag == Tag(10, kVarint)) {
      std::uint64_t v = 0;
      if (!r.ReadVarint(v)) return false;
      (tag == Tag(1, kVarint) ? c.id : c.taxels) = static_cast<std::int32_t>(v);
      continue;
    }
    if (!r.Skip(tag)) return false;
  }
  return true;
}

// FromProto's checks of one contact (CheckContact in schemas/tactile_convert.cpp).
bool ContactValid(const ContactSet::Contact& c) {
  bool finite = true;
  for (const double v :
       {c.x_m, c.y_m, c.force_n, c.orientation_rad, c.eccentricity, c.area_m2, c.peak_pressure_pa,
        c.phi_rad, c.shear_x_m, c.shear_y_m, c.velocity_x_m_s, c.velocity_y_m_s}) {
    finite &= std::isfinite(v);
  }
  return finite && c.taxels >= 0;
}

}  // namespace

void ContactSetEncoding::Set(const Message<ContactSet>& message, std::string_view source,
                             std::string_view frame_id, std::int64_t utc_offset_ns) {
  payload_ = &message.payload;
  header_ = {message.seq, message.stamp_ns + utc_offset_ns, message.origin_ns + utc_offset_ns,
             frame_id, source};
  header_body_ = wire::HeaderBodySize(header_);
  size_ = wire::MessageFieldSize(header_body_) + VarintFieldSize(payload_->sensor_id);
  count_ = std::clamp(payload_->count, 0, ContactSet::kMaxContacts);
  for (int i = 0; i < count_; ++i) {
    const std::size_t body = ContactBodySize(payload_->contacts[static_cast<std::size_t>(i)]);
    contact_body_[static_cast<std::size_t>(i)] = body;
    size_ += wire::MessageFieldSize(body);
  }
}

void ContactSetEncoding::EncodeTo(std::uint8_t* out) const {
  std::uint8_t* p = wire::WriteHeaderField(header_, header_body_, out);
  p = WriteVarintField(Tag(2, kVarint), payload_->sensor_id, p);
  for (int i = 0; i < count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    p = wire::WriteMessageStart(Tag(3, kLength), contact_body_[k], p);
    p = WriteContactBody(payload_->contacts[k], p);
  }
}

bool DecodeContactSet(std::string_view bytes, ContactSet& out, WireEnvelope& envelope) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) return false;
  envelope = {};
  out.sensor_id = 0;
  int count = 0;
  wire::Reader r(bytes);
  while (!r.done()) {
    std::uint32_t tag = 0;
    if (!r.ReadTag(tag)) return false;
    std::string_view body;
    std::uint64_t v = 0;
    switch (tag) {
      case Tag(1, kLength):
        if (!r.ReadLength(body) || !wire::DecodeHeader(body, envelope)) return false;
        break;
      case Tag(2, kVarint):
        if (!r.ReadVarint(v)) return false;
        out.sensor_id = static_cast<std::uint32_t>(v);
        break;
      case Tag(3, kLength): {
        // A ninth contact: FromProto rejects, the generic path says why.
        if (!r.ReadLength(body) || count == ContactSet::kMaxContacts) return false;
        ContactSet::Contact& c = out.contacts[static_cast<std::size_t>(count++)];
        c = ContactSet::Contact{};
        if (!DecodeContact(body, c) || !ContactValid(c)) return false;
        break;
      }
      default:
        if (!r.Skip(tag)) return false;
    }
  }
  out.count = count;
  for (int i = count; i < ContactSet::kMaxContacts; ++i) {
    out.contacts[static_cast<std::size_t>(i)] = ContactSet::Contact{};
  }
  return true;
}

}  // namespace vtp::io
