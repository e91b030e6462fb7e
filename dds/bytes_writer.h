#pragma once
/// @file
/// Publishes opaque bytes (serialized protobuf) on a DDS topic of OctetTopicType.
///
/// ```cpp
/// vtp::dds::Participant participant({.transport = vtp::dds::Transport::kShm});
/// vtp::dds::BytesWriter writer(participant, "vtp/left/contacts", "vtp::ContactSet",
///                              vtp::dds::QosProfileByName("sensor", 4));
/// writer.Write(bytes);
/// ```

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "dds/octet_topic_type.h"
#include "dds/participant.h"
#include "dds/qos_profile.h"

namespace vtp::dds {

/// One DataWriter. `participant` must outlive it. Write is thread-safe.
class BytesWriter {
 public:
  /// Throws ConfigError for a topic/type clash (see Participant::AcquireTopic) and
  /// std::runtime_error when Fast DDS refuses the writer.
  BytesWriter(Participant& participant, const std::string& topic_name, const std::string& type_name,
              const QosProfile& qos,
              std::uint32_t max_payload_bytes = OctetTopicType::kDefaultMaxPayloadBytes);
  ~BytesWriter();

  BytesWriter(const BytesWriter&) = delete;
  BytesWriter& operator=(const BytesWriter&) = delete;

  /// Publishes one sample. False, and counted in failed(), when the payload exceeds
  /// max_payload_bytes or Fast DDS rejects the write. The bytes are copied once, into
  /// the DDS payload; nothing is allocated here.
  bool Write(std::span<const std::uint8_t> bytes);
  /// Publishes one sample whose octets `encoder` writes straight into the DDS payload
  /// (no intermediate buffer); otherwise as Write(bytes).
  bool Write(const OctetEncoder& encoder);

  std::uint64_t written() const { return written_.load(std::memory_order_relaxed); }
  std::uint64_t failed() const { return failed_.load(std::memory_order_relaxed); }
  /// Readers currently matched.
  int matched_readers() const;

  /// Waits until at least `count` readers are matched; false on timeout.
  bool WaitForReaders(int count, std::chrono::milliseconds timeout) const;
  /// Reliable writers: waits until every matched reader acknowledged every sample.
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) const;

 private:
  class Listener final : public eprosima::fastdds::dds::DataWriterListener {
   public:
    explicit Listener(BytesWriter& owner) : owner_(owner) {}
    void on_publication_matched(
        eprosima::fastdds::dds::DataWriter* writer,
        const eprosima::fastdds::dds::PublicationMatchedStatus& status) override;

   private:
    BytesWriter& owner_;
  };

  Participant& participant_;
  std::uint32_t max_payload_bytes_;
  Listener listener_{*this};
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;

  bool WriteSample(std::size_t size);  // requires write_mutex_

  std::mutex write_mutex_;
  OctetSample sample_;  // guarded by write_mutex_; its view or encoder is set per write

  mutable std::mutex match_mutex_;
  mutable std::condition_variable match_changed_;
  int matched_ = 0;  // guarded by match_mutex_

  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> failed_{0};
};

}  // namespace vtp::dds
