#pragma once
/// @file
/// The vtp.v1.Header sub-message (field 1 of every wire type) for the hand-written
/// codecs: its size, its bytes (exactly as protobuf writes a present Header) and its
/// decoding into a WireEnvelope (wire_format.h's strict reader).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "wire/wire_format.h"
#include "wire/wire_type.h"

namespace vtp::io::wire {

/// The header of one outgoing message.
struct HeaderFields {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::int64_t origin_ns = 0;
  std::string_view frame_id;
  std::string_view source;
};

inline std::size_t HeaderBodySize(const HeaderFields& h) {
  return VarintFieldSize(h.seq) + VarintFieldSize(static_cast<std::uint64_t>(h.stamp_ns)) +
         VarintFieldSize(static_cast<std::uint64_t>(h.origin_ns)) + StringFieldSize(h.frame_id) +
         StringFieldSize(h.source);
}

/// Writes field 1 (always present: the wire types always set it) of `body` bytes.
inline std::uint8_t* WriteHeaderField(const HeaderFields& h, std::size_t body, std::uint8_t* p) {
  p = WriteMessageStart(Tag(1, kLength), body, p);
  p = WriteVarintField(Tag(1, kVarint), h.seq, p);
  p = WriteVarintField(Tag(2, kVarint), static_cast<std::uint64_t>(h.stamp_ns), p);
  p = WriteVarintField(Tag(3, kVarint), static_cast<std::uint64_t>(h.origin_ns), p);
  p = WriteStringField(Tag(4, kLength), h.frame_id, p);
  return WriteStringField(Tag(5, kLength), h.source, p);
}

/// Merges a Header's bytes into `envelope` (as protobuf merges a repeated sub-message:
/// fields present override). False for what the strict reader does not vouch for.
inline bool DecodeHeader(std::string_view body, WireEnvelope& envelope) {
  Reader r(body);
  // protobuf's order first (each field optional), then any order.
  if (!r.TryVarint(Tag(1, kVarint), envelope.seq) ||
      !r.TryVarint(Tag(2, kVarint), envelope.stamp_ns) ||
      !r.TryVarint(Tag(3, kVarint), envelope.origin_ns)) {
    return false;
  }
  std::uint64_t v = 0;
  std::string_view text;
  while (!r.done()) {
    std::uint32_t tag = 0;
    if (!r.ReadTag(tag)) return false;
    switch (tag) {
      case Tag(1, kVarint):
        if (!r.ReadVarint(v)) return false;
        envelope.seq = v;
        break;
      case Tag(2, kVarint):
        if (!r.ReadVarint(v)) return false;
        envelope.stamp_ns = static_cast<std::int64_t>(v);
        break;
      case Tag(3, kVarint):
        if (!r.ReadVarint(v)) return false;
        envelope.origin_ns = static_cast<std::int64_t>(v);
        break;
      case Tag(4, kLength):  // frame_id and source: only proto3's UTF-8 check applies
      case Tag(5, kLength):
        if (!r.ReadLength(text) || !AllAscii(text)) return false;
        break;
      default:
        if (!r.Skip(tag)) return false;
    }
  }
  return true;
}

}  // namespace vtp::io::wire
