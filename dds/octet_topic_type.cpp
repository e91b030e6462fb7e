#include "dds/octet_topic_type.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "pipeline/config_error.h"

namespace vtp::dds {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

// Encapsulation identifiers (RTPS 2.3 §10.2): byte 0 is always 0, byte 1 the kind.
constexpr std::uint8_t kCdrBigEndian = 0x00;
constexpr std::uint8_t kCdrLittleEndian = 0x01;

}  // namespace

OctetTopicType::OctetTopicType(const std::string& type_name, std::uint32_t max_payload_bytes)
    : max_payload_bytes_(max_payload_bytes) {
  Require(!type_name.empty(), "type_name", "''", "a DDS type name is required");
  Require(max_payload_bytes >= 1 && max_payload_bytes <= kMaxPayloadLimit, "max_payload_bytes",
          max_payload_bytes, "must be in 1.." + std::to_string(kMaxPayloadLimit));
  setName(type_name.c_str());
  m_typeSize = kOverheadBytes + max_payload_bytes_;
  m_isGetKeyDefined = false;
  // No XTypes type object: peers match on the type name alone.
  auto_fill_type_object(false);
  auto_fill_type_information(false);
}

bool OctetTopicType::serialize(void* data, SerializedPayload_t* payload) {
  const auto& sample = *static_cast<const OctetSample*>(data);
  const std::size_t count = sample.write_size();
  if (count > max_payload_bytes_) return false;
  const std::uint32_t size = kOverheadBytes + static_cast<std::uint32_t>(count);
  if (payload == nullptr || payload->data == nullptr || payload->max_size < size) return false;

  // Little-endian CDR: encapsulation header, the sequence length, the octets (an octet
  // sequence needs no alignment padding). Written by hand: the payload is the only buffer.
  std::uint8_t* out = payload->data;
  out[0] = 0x00;
  out[1] = kCdrLittleEndian;
  out[2] = 0x00;
  out[3] = 0x00;
  const auto length = static_cast<std::uint32_t>(count);
  for (int i = 0; i < 4; ++i) out[4 + i] = static_cast<std::uint8_t>(length >> (8 * i));
  if (sample.encoder != nullptr) {
    sample.encoder->EncodeTo(out + kOverheadBytes);
  } else if (count > 0) {
    const std::uint8_t* octets =
        sample.view.data() != nullptr ? sample.view.data() : sample.bytes.data();
    std::memcpy(out + kOverheadBytes, octets, count);
  }
  payload->encapsulation = CDR_LE;
  payload->length = size;
  return true;
}

bool OctetTopicType::deserialize(SerializedPayload_t* payload, void* data) {
  auto& sample = *static_cast<OctetSample*>(data);
  sample.bytes.clear();
  sample.valid = false;
  if (payload == nullptr || payload->data == nullptr) return false;
  const std::uint32_t length = payload->length;
  if (length < kOverheadBytes || length > payload->max_size) return false;
  // Only plain CDR: a parameter list or XCDR2 encapsulation is not this type.
  const std::uint8_t* raw = payload->data;
  if (raw[0] != 0 || (raw[1] != kCdrBigEndian && raw[1] != kCdrLittleEndian)) return false;
  const bool little_endian = raw[1] == kCdrLittleEndian;
  std::uint32_t count = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t octet = raw[4 + i];
    count |= octet << (8 * (little_endian ? i : 3 - i));
  }
  // Checked before copying: a forged length must not allocate or overrun.
  if (count > length - kOverheadBytes || count > max_payload_bytes_) return false;
  sample.bytes.assign(raw + kOverheadBytes, raw + kOverheadBytes + count);
  payload->encapsulation = little_endian ? CDR_LE : CDR_BE;
  sample.valid = true;
  return true;
}

std::function<std::uint32_t()> OctetTopicType::getSerializedSizeProvider(void* data) {
  const std::size_t payload_bytes = static_cast<const OctetSample*>(data)->write_size();
  // Clamped: an oversized sample asks for no more than the maximum, then fails to
  // serialize, instead of making Fast DDS allocate its full size first.
  const auto size =
      static_cast<std::uint32_t>(std::min<std::size_t>(kOverheadBytes + payload_bytes, m_typeSize));
  return [size]() { return size; };
}

void* OctetTopicType::createData() { return new OctetSample(); }

void OctetTopicType::deleteData(void* data) { delete static_cast<OctetSample*>(data); }

bool OctetTopicType::getKey(void* /*data*/, eprosima::fastrtps::rtps::InstanceHandle_t* /*handle*/,
                            bool /*force_md5*/) {
  return false;
}

}  // namespace vtp::dds
