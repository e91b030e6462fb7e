#pragma once
/// @file
/// Fast DDS TopicDataType for one geometry_msgs type (geometry_msgs.h), with the ROS 2
/// DDS type name and the XCDR1 layout of geometry_msgs_cdr.h. Keyless.
///
/// `m_typeSize` is the largest sample (frame_id of kMaxFrameIdBytes): never 0, which
/// would crash create_datawriter. getSerializedSizeProvider gives each sample's exact
/// size. A sample with a longer frame_id fails to serialize (the write is refused).

#include <cstdint>
#include <functional>
#include <string>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "dds/ros2/geometry_msgs.h"
#include "dds/ros2/geometry_msgs_cdr.h"

namespace vtp::dds::ros2 {

template <class T>
class Ros2TopicType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  static constexpr std::uint32_t kMaxSampleBytes = SerializedSampleBytes<T>(kMaxFrameIdBytes);

  Ros2TopicType() {
    setName(std::string(T::kRos2TypeName).c_str());
    m_typeSize = kMaxSampleBytes;
    m_isGetKeyDefined = false;
    // Plain XCDR1 and no XTypes type object, as rmw_fastrtps: peers match on the name.
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const T& message = *static_cast<const T*>(data);
    if (message.header.frame_id.size() > kMaxFrameIdBytes) return false;
    if (payload == nullptr || payload->data == nullptr) return false;
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->max_size);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    try {
      cdr.serialize_encapsulation();  // 00 01 00 00, then alignment restarts at the body
      Serialize(cdr, message);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
    payload->encapsulation = CDR_LE;
    payload->length = static_cast<std::uint32_t>(cdr.getSerializedDataLength());
    return true;
  }

  /// Accepts big- and little-endian plain CDR; false for anything short or malformed.
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    T& message = *static_cast<T*>(data);
    if (payload == nullptr || payload->data == nullptr || payload->length < kEncapsulationBytes ||
        payload->length > payload->max_size) {
      return false;
    }
    const std::uint8_t* raw = payload->data;
    if (raw[0] != 0 || raw[1] > 1) return false;  // CDR_BE or CDR_LE only
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->length);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    try {
      cdr.read_encapsulation();
      Deserialize(cdr, message);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const std::size_t n = static_cast<const T*>(data)->header.frame_id.size();
    const std::uint32_t size = n > kMaxFrameIdBytes
                                   ? kMaxSampleBytes
                                   : SerializedSampleBytes<T>(static_cast<std::uint32_t>(n));
    return [size]() { return size; };
  }

  void* createData() override { return new T(); }
  void deleteData(void* data) override { delete static_cast<T*>(data); }

  bool getKey(void* /*data*/, eprosima::fastrtps::rtps::InstanceHandle_t* /*handle*/,
              bool /*force_md5*/) override {
    return false;
  }
  bool is_bounded() const override { return false; }
  bool is_plain() const override { return false; }
};

}  // namespace vtp::dds::ros2
