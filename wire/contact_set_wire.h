#pragma once
/// @file
/// The hand-written wire codec of ContactSet (the hot type of the DDS path): writes the
/// bytes protobuf writes for vtp.v1.ContactSet (schemas/vtp/tactile.proto, still the
/// schema of record) straight from the payload, and decodes them straight into it with
/// every check of FromProto, with no protobuf message in between. ProtoWireType uses it
/// through ContactSetWire; anything the decoder does not accept goes the generic
/// protobuf way (which rejects it with its reason, or accepts a well-formed form the
/// decoder does not handle, see wire_format.h), so the result is always protobuf's.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pipeline/message.h"
#include "stages/tactile/tactile_frame.h"
#include "wire/header_wire.h"
#include "wire/wire_type.h"

namespace vtp::io {

/// One ContactSet message's encoding; Set measures it, EncodeTo writes it.
class ContactSetEncoding final : public WireEncoding {
 public:
  /// `message`, `source` and `frame_id` must outlive the EncodeTo calls.
  void Set(const Message<ContactSet>& message, std::string_view source, std::string_view frame_id,
           std::int64_t utc_offset_ns = 0);
  std::size_t size() const override { return size_; }
  void EncodeTo(std::uint8_t* out) const override;

 private:
  const ContactSet* payload_ = nullptr;
  wire::HeaderFields header_;
  std::size_t header_body_ = 0;
  int count_ = 0;  // contacts written: count clamped to 0..kMaxContacts, as ToProto does
  std::array<std::size_t, ContactSet::kMaxContacts> contact_body_{};
  std::size_t size_ = 0;
};

/// Decodes vtp.v1.ContactSet bytes into `out` and the header into `envelope`. True only
/// when protobuf's parse and FromProto would accept them with this result; false
/// (leaving `out` and `envelope` garbage) for a reject and for any form it does not
/// handle. Allocates nothing.
bool DecodeContactSet(std::string_view bytes, ContactSet& out, WireEnvelope& envelope);

/// ProtoWireType's hook (its third parameter) for ContactSet.
struct ContactSetWire {
  using Encoding = ContactSetEncoding;
  static bool Decode(std::string_view bytes, ContactSet& out, WireEnvelope& envelope) {
    return DecodeContactSet(bytes, out, envelope);
  }
};

}  // namespace vtp::io
