#pragma once
/// @file
/// The hand-written wire codec of Twist: the bytes protobuf writes for vtp.v1.Twist
/// (schemas/vtp/fusion.proto, the schema of record) straight from the payload, and their
/// decoding straight into it with every check of FromProto. As contact_set_wire.h: what
/// the decoder does not accept goes the generic protobuf way.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pipeline/message.h"
#include "stages/fusion/fusion_types.h"
#include "wire/header_wire.h"
#include "wire/wire_type.h"

namespace vtp::io {

/// One Twist message's encoding; Set measures it, EncodeTo writes it.
class TwistEncoding final : public WireEncoding {
 public:
  /// `message`, `source` and `frame_id` must outlive the EncodeTo calls.
  void Set(const Message<Twist>& message, std::string_view source, std::string_view frame_id,
           std::int64_t utc_offset_ns = 0);
  std::size_t size() const override { return size_; }
  void EncodeTo(std::uint8_t* out) const override;

 private:
  const Twist* payload_ = nullptr;
  wire::HeaderFields header_;
  std::size_t header_body_ = 0;
  std::size_t linear_body_ = 0;
  std::size_t angular_body_ = 0;
  std::size_t size_ = 0;
};

/// As DecodeContactSet, for vtp.v1.Twist.
bool DecodeTwist(std::string_view bytes, Twist& out, WireEnvelope& envelope);

/// ProtoWireType's hook (its third parameter) for Twist.
struct TwistWire {
  using Encoding = TwistEncoding;
  static bool Decode(std::string_view bytes, Twist& out, WireEnvelope& envelope) {
    return DecodeTwist(bytes, out, envelope);
  }
};

}  // namespace vtp::io
