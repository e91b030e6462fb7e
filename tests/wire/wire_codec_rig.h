#pragma once
/// @file
/// Shared pieces of the hand-written codec tests (wire_codec_*_test.cpp): per-type
/// traits, random payloads with edge values, protobuf's reference encode and decode
/// (ToProto + SerializeAsString, ParseFromArray + FromProto), the codec's, and a
/// bit-exact comparison of payloads.

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <string_view>

#include "pipeline/message.h"
#include "schemas/fusion_convert.h"
#include "schemas/tactile_convert.h"
#include "wire/contact_set_wire.h"
#include "wire/twist_wire.h"

namespace vtp::io::codec_test {

using Rng = std::mt19937_64;

template <class T>
struct Decoded {
  bool ok = false;
  T payload{};
  WireEnvelope envelope;
};

inline bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

inline std::uint64_t Pick(Rng& rng, std::initializer_list<std::uint64_t> edges) {
  if (rng() % 3 == 0) return rng();
  return edges.begin()[rng() % edges.size()];
}

/// Edge values (zeros of both signs, denormals, extremes) or a random finite value; with
/// `any_bits`, also NaN, infinities and random bit patterns.
inline double RandomDouble(Rng& rng, bool any_bits) {
  constexpr double kEdges[] = {0.0,      -0.0,
                               1.0,      -1.5,
                               4.9e-324, -2.2250738585072014e-308,
                               1e-9,     3e8,
                               -1e300,   std::numeric_limits<double>::max()};
  switch (rng() % 4) {
    case 0:
      return kEdges[rng() % std::size(kEdges)];
    case 1:
      if (any_bits) {
        const double odd[] = {
            std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity(), std::bit_cast<double>(rng())};
        return odd[rng() % 4];
      }
      [[fallthrough]];
    default:
      return std::uniform_real_distribution<double>(-1e3, 1e3)(rng);
  }
}

/// ASCII (with NUL and DEL) of length 0..max_size.
inline std::string RandomAscii(Rng& rng, std::size_t max_size) {
  std::string s(rng() % (max_size + 1), ' ');
  for (char& c : s) c = static_cast<char>(rng() % 128);
  return s;
}

inline std::int32_t RandomInt32(Rng& rng, bool non_negative) {
  const auto v = static_cast<std::int32_t>(
      Pick(rng, {0, 1, 127, 128, 0xffffffffu, 0x80000000u, 0x7fffffffu, 300}));
  return non_negative && v < 0 ? -(v + 1) : v;
}

inline Message<ContactSet> RandomMessage(Rng& rng, const ContactSet*, bool valid) {
  Message<ContactSet> m;
  ContactSet& s = m.payload;
  s.sensor_id = static_cast<std::uint32_t>(Pick(rng, {0, 1, 127, 128, 16384, 0xffffffffu}));
  const int counts[] = {0, 1, 2, 7, 8, 8, -3, 9, 40};
  s.count = valid ? static_cast<int>(rng() % 9) : counts[rng() % std::size(counts)];
  for (ContactSet::Contact& c : s.contacts) {
    c.id = RandomInt32(rng, false);
    c.taxels = RandomInt32(rng, valid);
    for (double* v : {&c.x_m, &c.y_m, &c.force_n, &c.orientation_rad, &c.eccentricity, &c.area_m2,
                      &c.peak_pressure_pa, &c.phi_rad, &c.shear_x_m, &c.shear_y_m,
                      &c.velocity_x_m_s, &c.velocity_y_m_s}) {
      *v = RandomDouble(rng, !valid);
    }
  }
  m.seq = Pick(rng, {0, 1, 127, 128, 1ull << 63, ~0ull});
  m.stamp_ns = static_cast<std::int64_t>(Pick(rng, {0, 1, ~0ull, 1ull << 63, (1ull << 63) - 1}));
  m.origin_ns = static_cast<std::int64_t>(Pick(rng, {0, 2, ~0ull, 1ull << 63, 1ull << 40}));
  return m;
}

inline Message<Twist> RandomMessage(Rng& rng, const Twist*, bool valid) {
  Message<Twist> m;
  Twist& t = m.payload;
  t.body.assign(RandomAscii(rng, 31));
  t.base.assign(RandomAscii(rng, 31));
  t.expressed_in.assign(RandomAscii(rng, 31));
  for (int i = 0; i < 3; ++i) {
    t.linear_m_s[i] = RandomDouble(rng, !valid);
    t.angular_rad_s[i] = RandomDouble(rng, !valid);
  }
  m.seq = Pick(rng, {0, 1, 127, 128, 1ull << 63, ~0ull});
  m.stamp_ns = static_cast<std::int64_t>(Pick(rng, {0, 1, ~0ull, 1ull << 63, (1ull << 63) - 1}));
  m.origin_ns = static_cast<std::int64_t>(Pick(rng, {0, 2, ~0ull, 1ull << 63, 1ull << 40}));
  return m;
}

inline bool Same(const ContactSet& a, const ContactSet& b) {
  if (a.sensor_id != b.sensor_id || a.count != b.count) return false;
  for (std::size_t i = 0; i < a.contacts.size(); ++i) {
    const ContactSet::Contact& x = a.contacts[i];
    const ContactSet::Contact& y = b.contacts[i];
    if (x.id != y.id || x.taxels != y.taxels || !SameBits(x.x_m, y.x_m) ||
        !SameBits(x.y_m, y.y_m) || !SameBits(x.force_n, y.force_n) ||
        !SameBits(x.orientation_rad, y.orientation_rad) ||
        !SameBits(x.eccentricity, y.eccentricity) || !SameBits(x.area_m2, y.area_m2) ||
        !SameBits(x.peak_pressure_pa, y.peak_pressure_pa) || !SameBits(x.phi_rad, y.phi_rad) ||
        !SameBits(x.shear_x_m, y.shear_x_m) || !SameBits(x.shear_y_m, y.shear_y_m) ||
        !SameBits(x.velocity_x_m_s, y.velocity_x_m_s) ||
        !SameBits(x.velocity_y_m_s, y.velocity_y_m_s)) {
      return false;
    }
  }
  return true;
}

inline bool Same(const Twist& a, const Twist& b) {
  for (int i = 0; i < 3; ++i) {
    if (!SameBits(a.linear_m_s[i], b.linear_m_s[i]) ||
        !SameBits(a.angular_rad_s[i], b.angular_rad_s[i])) {
      return false;
    }
  }
  return a.body == b.body && a.base == b.base && a.expressed_in == b.expressed_in;
}

inline bool SameEnvelope(const WireEnvelope& a, const WireEnvelope& b) {
  return a.seq == b.seq && a.stamp_ns == b.stamp_ns && a.origin_ns == b.origin_ns;
}

template <class T>
struct Codec;

/// The codec's Encoding and Decode (the wire type's hook) and the protobuf message.
template <>
struct Codec<ContactSet> : ContactSetWire {
  using Proto = v1::ContactSet;
};

template <>
struct Codec<Twist> : TwistWire {
  using Proto = v1::Twist;
};

/// protobuf's bytes of `m`: what the generic wire type writes (ToProto, then the header).
template <class T>
std::string ProtoBytes(const Message<T>& m, std::string_view source, std::string_view frame_id) {
  typename Codec<T>::Proto proto;
  ToProto(m.payload, &proto);
  v1::Header* h = proto.mutable_header();
  h->set_seq(m.seq);
  h->set_stamp_ns(m.stamp_ns);
  h->set_origin_ns(m.origin_ns);
  h->set_frame_id(std::string(frame_id));
  h->set_source(std::string(source));
  return proto.SerializeAsString();
}

template <class T>
std::string CodecBytes(const Message<T>& m, std::string_view source, std::string_view frame_id) {
  typename Codec<T>::Encoding encoding;
  encoding.Set(m, source, frame_id);
  std::string bytes(encoding.size(), '\xAA');
  encoding.EncodeTo(reinterpret_cast<std::uint8_t*>(bytes.data()));
  return bytes;
}

/// protobuf's verdict and result: ParseFromArray + FromProto, as the generic path.
template <class T>
Decoded<T> ProtoDecode(std::string_view bytes) {
  Decoded<T> d;
  typename Codec<T>::Proto proto;
  d.ok = proto.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())) &&
         FromProto(proto, &d.payload);
  d.envelope = {proto.header().seq(), proto.header().stamp_ns(), proto.header().origin_ns()};
  return d;
}

template <class T>
Decoded<T> CodecDecode(std::string_view bytes) {
  Decoded<T> d;
  d.ok = Codec<T>::Decode(bytes, d.payload, d.envelope);
  return d;
}

/// The codec accepts only what protobuf accepts, with protobuf's result.
template <class T>
::testing::AssertionResult CodecAgrees(std::string_view bytes) {
  const Decoded<T> fast = CodecDecode<T>(bytes);
  if (!fast.ok) return ::testing::AssertionSuccess();
  const Decoded<T> ref = ProtoDecode<T>(bytes);
  if (!ref.ok) return ::testing::AssertionFailure() << "the codec accepts what protobuf rejects";
  if (!Same(fast.payload, ref.payload)) return ::testing::AssertionFailure() << "payloads differ";
  if (!SameEnvelope(fast.envelope, ref.envelope))
    return ::testing::AssertionFailure() << "envelopes differ";
  return ::testing::AssertionSuccess();
}

}  // namespace vtp::io::codec_test
