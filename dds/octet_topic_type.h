#pragma once
/// @file
/// The one DDS data type vtpipe publishes: opaque bytes (a serialized protobuf message)
/// carried as a CDR `sequence<octet>`.
///
/// Every sample on the wire is the standard RTPS serialized payload of the IDL
///
///     struct Bytes { sequence<octet> bytes; };
///
/// that is: the 4-byte encapsulation header (`00 01 00 00` for little-endian CDR), the
/// sequence length as a uint32 in that byte order, then the octets. Any DDS vendor reads
/// it with that one-line IDL; the DDS type name is the protobuf full name with `::`
/// (`vtp::ContactSet`), so the name says how to parse the bytes.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace vtp::dds {

/// Writes a sample's octets straight into the DDS payload (write side), so that a
/// message serializer (protobuf's SerializeWithCachedSizesToArray) needs no buffer of
/// its own and no copy. size() must not change between the calls of one write.
class OctetEncoder {
 public:
  virtual ~OctetEncoder() = default;
  /// Octets EncodeTo writes.
  virtual std::size_t size() const = 0;
  /// Writes exactly size() octets to `out`.
  virtual void EncodeTo(std::uint8_t* out) const = 0;
};

/// One sample of an OctetTopicType topic.
///
/// The octets written are, in this order of precedence: `encoder`'s, `view`, `bytes`.
/// A reader's sample always receives them in `bytes` (its capacity is reused, so a
/// steady stream does not allocate).
struct OctetSample {
  std::vector<std::uint8_t> bytes;
  /// Not on the wire. Set by OctetTopicType::deserialize: false when it rejected the
  /// payload. Fast DDS 2.9 discards such a sample inside take() and reports only
  /// RETCODE_NO_DATA (older releases returned it as if valid), so this flag is how a
  /// reader tells "undecodable" from "nothing there" or "empty".
  bool valid = true;
  /// Write side only, not owned: octets to write instead of `bytes` (no copy).
  std::span<const std::uint8_t> view = {};
  /// Write side only, not owned: writes the octets itself (no copy, no buffer).
  const OctetEncoder* encoder = nullptr;

  /// Octets serialize() would write.
  std::size_t write_size() const {
    if (encoder != nullptr) return encoder->size();
    return view.data() != nullptr ? view.size() : bytes.size();
  }
};

/// TopicDataType for OctetSample. Keyless, unbounded (variable size), not plain.
///
/// `m_typeSize` (which Fast DDS 2.9 uses to size its payload pools and which must not
/// be 0, or create_datawriter crashes) is set to the largest serialized sample: 4
/// (encapsulation) + 4 (length) + `max_payload_bytes`. Endpoints should use a dynamic
/// history memory policy so that this maximum is never preallocated (ToDataWriterQos
/// and ToDataReaderQos do).
class OctetTopicType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  /// Largest payload accepted by default: 16 MiB.
  static constexpr std::uint32_t kDefaultMaxPayloadBytes = 16u << 20;
  /// Upper limit for max_payload_bytes (keeps every size arithmetic in 32 bits).
  static constexpr std::uint32_t kMaxPayloadLimit = 1u << 30;
  /// Serialized bytes around the payload: encapsulation header and sequence length.
  static constexpr std::uint32_t kOverheadBytes = 8;

  /// `type_name` is the DDS type name (e.g. `vtp::ContactSet`). Throws ConfigError when
  /// the name is empty or `max_payload_bytes` is not in 1..kMaxPayloadLimit.
  explicit OctetTopicType(const std::string& type_name,
                          std::uint32_t max_payload_bytes = kDefaultMaxPayloadBytes);

  std::uint32_t max_payload_bytes() const { return max_payload_bytes_; }

  /// Writes the OctetSample at `data` into `payload` as little-endian CDR. False (payload
  /// untouched) when the sample exceeds max_payload_bytes or payload->max_size.
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;

  /// Reads `payload` into the OctetSample at `data`. Accepts big- and little-endian
  /// plain CDR (trailing padding is ignored). Returns false, leaving the sample empty
  /// with `valid == false`, for anything malformed: a short header, another
  /// encapsulation kind, a length beyond the buffer or above max_payload_bytes.
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;

  /// Keyless type: there is no key to compute.
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override;

  bool is_bounded() const override { return false; }
  bool is_plain() const override { return false; }

 private:
  std::uint32_t max_payload_bytes_;
};

}  // namespace vtp::dds
