#pragma once
/// @file
/// Protobuf wire-format primitives for the hand-written codecs of the hot wire types
/// (contact_set_wire.h, twist_wire.h): sizes and writers that give exactly the bytes
/// protobuf's serializer gives for proto3 fields, and a bounds-checked reader.
///
/// The reader is deliberately stricter than protobuf: it reads the canonical forms
/// protobuf writes and every well-formed variant it can vouch for, and returns false on
/// anything else (groups, tags longer than 2 bytes, 10-byte varints with stray high bits,
/// lengths past the end, field number 0, wire types 6 and 7). A codec that gets false
/// hands the bytes to the generic protobuf path, which has the final word (and the
/// reason), so strictness costs speed on odd input, never a wrong accept.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace vtp::io::wire {

static_assert(std::endian::native == std::endian::little,
              "the codecs copy doubles as protobuf's little-endian fixed64");

enum WireKind : std::uint32_t { kVarint = 0, kFixed64 = 1, kLength = 2, kFixed32 = 5 };

constexpr std::uint32_t Tag(std::uint32_t field, WireKind kind) { return field << 3 | kind; }

// --- Write side ------------------------------------------------------------------------

inline std::size_t VarintSize(std::uint64_t v) {
  return static_cast<std::size_t>(std::bit_width(v | 1) + 6) / 7;
}

inline std::uint8_t* WriteVarint(std::uint64_t v, std::uint8_t* p) {
  while (v >= 0x80) {
    *p++ = static_cast<std::uint8_t>(v | 0x80);
    v >>= 7;
  }
  *p++ = static_cast<std::uint8_t>(v);
  return p;
}

/// proto3 leaves a double out when its bits are 0 (+0.0; -0.0 is written).
inline bool DoublePresent(double v) { return std::bit_cast<std::uint64_t>(v) != 0; }

/// Bytes of a double field (tag below 128) when present, else 0.
inline std::size_t DoubleFieldSize(double v) { return DoublePresent(v) ? 9 : 0; }

inline std::uint8_t* WriteDoubleField(std::uint8_t tag, double v, std::uint8_t* p) {
  if (!DoublePresent(v)) return p;
  *p++ = tag;
  std::memcpy(p, &v, 8);  // little-endian host (static_assert above): protobuf's order
  return p + 8;
}

/// Bytes of a varint field (tag below 128) when non-zero, else 0. Signed int32/int64
/// values are passed sign-extended to 64 bits, as protobuf writes them.
inline std::size_t VarintFieldSize(std::uint64_t v) { return v != 0 ? 1 + VarintSize(v) : 0; }

inline std::uint8_t* WriteVarintField(std::uint8_t tag, std::uint64_t v, std::uint8_t* p) {
  if (v == 0) return p;
  *p++ = tag;
  return WriteVarint(v, p);
}

/// Bytes of a string field (tag below 128) when non-empty, else 0.
inline std::size_t StringFieldSize(std::string_view s) {
  return s.empty() ? 0 : 1 + VarintSize(s.size()) + s.size();
}

inline std::uint8_t* WriteStringField(std::uint8_t tag, std::string_view s, std::uint8_t* p) {
  if (s.empty()) return p;
  *p++ = tag;
  p = WriteVarint(s.size(), p);
  std::memcpy(p, s.data(), s.size());
  return p + s.size();
}

/// Bytes of a present sub-message field (tag below 128) of `body` bytes.
inline std::size_t MessageFieldSize(std::size_t body) { return 1 + VarintSize(body) + body; }

/// Writes the tag and length of a sub-message; its body follows.
inline std::uint8_t* WriteMessageStart(std::uint8_t tag, std::size_t body, std::uint8_t* p) {
  *p++ = tag;
  return WriteVarint(body, p);
}

// --- Read side -------------------------------------------------------------------------

/// Whether protobuf's proto3 UTF-8 check surely passes: every byte ASCII. (Other valid
/// UTF-8 goes the generic way.)
inline bool AllAscii(std::string_view s) {
  unsigned char any = 0;
  for (const char c : s) any |= static_cast<unsigned char>(c);
  return any < 0x80;
}

class Reader {
 public:
  explicit Reader(std::string_view bytes)
      : p_(reinterpret_cast<const std::uint8_t*>(bytes.data())), end_(p_ + bytes.size()) {}

  bool done() const { return p_ == end_; }

  /// When the next field is the double of one-byte `tag`, reads it into `v`; else
  /// leaves everything as is. For decoding protobuf's canonical field order quickly.
  void TryDouble(std::uint8_t tag, double& v) {
    if (end_ - p_ >= 9 && *p_ == tag) {
      std::memcpy(&v, p_ + 1, 8);
      p_ += 9;
    }
  }
  /// When the next byte is the one-byte `tag`, consumes it and returns true.
  bool TryTag(std::uint8_t tag) {
    if (p_ == end_ || *p_ != tag) return false;
    ++p_;
    return true;
  }
  /// When the next field is the varint of one-byte `tag`, reads it into `v` (cast as
  /// protobuf does: int32 keeps the low 32 bits); else leaves everything as is. False only
  /// when the tag is there but its varint is malformed.
  template <class Int>
  bool TryVarint(std::uint8_t tag, Int& v) {
    if (!TryTag(tag)) return true;
    std::uint64_t raw = 0;
    if (!ReadVarint(raw)) return false;
    v = static_cast<Int>(raw);
    return true;
  }

  /// The next tag (field << 3 | wire kind) in at most 2 minimal bytes, field != 0.
  bool ReadTag(std::uint32_t& tag) {
    if (p_ == end_) return false;
    std::uint32_t v = *p_++;
    if (v >= 0x80) {
      if (p_ == end_ || *p_ >= 0x80 || *p_ == 0) return false;
      v = (v & 0x7f) | static_cast<std::uint32_t>(*p_++) << 7;
    }
    tag = v;
    return (v >> 3) != 0;
  }
  bool ReadVarint(std::uint64_t& v) {
    if (p_ != end_ && *p_ < 0x80) {  // the common one-byte case
      v = *p_++;
      return true;
    }
    v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p_ == end_) return false;
      const std::uint64_t byte = *p_++;
      if (shift == 63 && byte > 1) return false;  // bits past 64 or a continuation
      v |= (byte & 0x7f) << shift;
      if (byte < 0x80) return true;
    }
    return false;
  }

  bool ReadDouble(double& v) {
    if (end_ - p_ < 8) return false;
    std::memcpy(&v, p_, 8);
    p_ += 8;
    return true;
  }

  /// A length-delimited field's bytes: a minimal length of at most the bytes left.
  bool ReadLength(std::string_view& bytes) {
    const std::uint8_t* start = p_;
    std::uint64_t n = 0;
    if (!ReadVarint(n) || static_cast<std::size_t>(p_ - start) != VarintSize(n) ||
        n > static_cast<std::uint64_t>(end_ - p_)) {
      return false;
    }
    bytes = {reinterpret_cast<const char*>(p_), static_cast<std::size_t>(n)};
    p_ += n;
    return true;
  }

  /// Skips the value of an unknown field (or a known one of another wire kind, which
  /// protobuf keeps as unknown). Groups and invalid kinds: false.
  bool Skip(std::uint32_t tag) {
    switch (tag & 7) {
      case kVarint: {
        std::uint64_t v = 0;
        return ReadVarint(v);
      }
      case kFixed64:
        return Advance(8);
      case kLength: {
        std::string_view bytes;
        return ReadLength(bytes);
      }
      case kFixed32:
        return Advance(4);
      default:
        return false;
    }
  }

 private:
  bool Advance(std::ptrdiff_t n) {
    if (end_ - p_ < n) return false;
    p_ += n;
    return true;
  }
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

}  // namespace vtp::io::wire
