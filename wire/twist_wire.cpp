#include "wire/twist_wire.h"

#include <climits>

namespace vtp::io {

using wire::DoubleFieldSize;
using wire::kFixed64;
using wire::kLength;
using wire::StringFieldSize;
using wire::Tag;
using wire::WriteDoubleField;
using wire::WriteStringField;

namespace {

constexpr std::size_t kNameCapacity = FixedString<32>::kCapacity;

// vtp.v1.Vector3: double x = 1, y = 2, z = 3.
std::size_t VectorBodySize(const Eigen::Vector3d& v) {
  return DoubleFieldSize(v.x()) + DoubleFieldSize(v.y()) + DoubleFieldSize(v.z());
}

std::uint8_t* WriteVectorField(std::uint8_t tag, const Eigen::Vector3d& v, std::size_t body,
                               std::uint8_t* p) {
  p = wire::WriteMessageStart(tag, body, p);
  p = WriteDoubleField(Tag(1, kFixed64), v.x(), p);
  p = WriteDoubleField(Tag(2, kFixed64), v.y(), p);
  return WriteDoubleField(Tag(3, kFixed64), v.z(), p);
}

// Merges a Vector3's bytes into `v`.
bool DecodeVector(std::string_view body, Eigen::Vector3d& v) {
  wire::Reader r(body);
  r.TryDouble(Tag(1, kFixed64), v[0]);  // protobuf's order first, then any order
  r.TryDouble(Tag(2, kFixed64), v[1]);
  r.TryDouble(Tag(3, kFixed64), v[2]);
  while (!r.done()) {
    std::uint32_t tag = 0;
    if (!r.ReadTag(tag)) return false;
    if (tag == Tag(1, kFixed64) || tag == Tag(2, kFixed64) || tag == Tag(3, kFixed64)) {
      if (!r.ReadDouble(v[static_cast<Eigen::Index>((tag >> 3) - 1)])) return false;
    } else if (!r.Skip(tag)) {
      return false;
    }
  }
  return true;
}

// A name FromProto takes as is (CheckName) and protobuf's UTF-8 check surely passes.
bool NameValid(std::string_view name) {
  return name.size() <= kNameCapacity && wire::AllAscii(name);
}

}  // namespace

void TwistEncoding::Set(const Message<Twist>& message, std::string_view source,
                        std::string_view frame_id, std::int64_t utc_offset_ns) {
  payload_ = &message.payload;
  header_ = {message.seq, message.stamp_ns + utc_offset_ns, message.origin_ns + utc_offset_ns,
             frame_id, source};
  header_body_ = wire::HeaderBodySize(header_);
  linear_body_ = VectorBodySize(payload_->linear_m_s);
  angular_body_ = VectorBodySize(payload_->angular_rad_s);
  // Both vectors are always present: ToProto sets them through mutable_*.
  size_ = wire::MessageFieldSize(header_body_) + StringFieldSize(payload_->body.view()) +
          StringFieldSize(payload_->base.view()) + StringFieldSize(payload_->expressed_in.view()) +
          wire::MessageFieldSize(linear_body_) + wire::MessageFieldSize(angular_body_);
}

void TwistEncoding::EncodeTo(std::uint8_t* out) const {
  std::uint8_t* p = wire::WriteHeaderField(header_, header_body_, out);
  p = WriteStringField(Tag(2, kLength), payload_->body.view(), p);
  p = WriteStringField(Tag(3, kLength), payload_->base.view(), p);
  p = WriteStringField(Tag(4, kLength), payload_->expressed_in.view(), p);
  p = WriteVectorField(Tag(5, kLength), payload_->linear_m_s, linear_body_, p);
  WriteVectorField(Tag(6, kLength), payload_->angular_rad_s, angular_body_, p);
}

bool DecodeTwist(std::string_view bytes, Twist& out, WireEnvelope& envelope) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) return false;
  envelope = {};
  std::string_view body, base, expressed_in;
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
  wire::Reader r(bytes);
  while (!r.done()) {
    std::uint32_t tag = 0;
    if (!r.ReadTag(tag)) return false;
    std::string_view field;
    switch (tag) {
      case Tag(1, kLength):
        if (!r.ReadLength(field) || !wire::DecodeHeader(field, envelope)) return false;
        break;
      case Tag(2, kLength):
        if (!r.ReadLength(body) || !NameValid(body)) return false;
        break;
      case Tag(3, kLength):
        if (!r.ReadLength(base) || !NameValid(base)) return false;
        break;
      case Tag(4, kLength):
        if (!r.ReadLength(expressed_in) || !NameValid(expressed_in)) return false;
        break;
      case Tag(5, kLength):
        if (!r.ReadLength(field) || !DecodeVector(field, linear)) return false;
        break;
      case Tag(6, kLength):
        if (!r.ReadLength(field) || !DecodeVector(field, angular)) return false;
        break;
      default:
        if (!r.Skip(tag)) return false;
    }
  }
  if (!linear.allFinite() || !angular.allFinite()) return false;
  out.body.assign(body);
  out.base.assign(base);
  out.expressed_in.assign(expressed_in);
  out.linear_m_s = linear;
  out.angular_rad_s = angular;
  return true;
}

}  // namespace vtp::io
