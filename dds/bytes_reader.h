#pragma once
/// @file
/// Subscribes to opaque bytes (serialized protobuf) on a DDS topic of OctetTopicType.
///
/// ```cpp
/// vtp::dds::BytesReader reader(participant, "vtp/left/contacts", "vtp::ContactSet",
///     vtp::dds::QosProfileByName("sensor", 4),
///     [](std::span<const std::uint8_t> bytes, const vtp::dds::SampleMeta& meta) { ... });
/// ```
///
/// The callback runs on a Fast DDS listener thread, one sample at a time, in arrival
/// order per writer. A sample whose payload does not decode is counted in undecodable()
/// and skipped; an exception escaping the callback is counted in callback_errors() and
/// swallowed, since it cannot cross into Fast DDS's thread.

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <span>
#include <string>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "dds/octet_topic_type.h"
#include "dds/participant.h"
#include "dds/qos_profile.h"

namespace vtp::dds {

/// What DDS says about a sample, without Fast DDS types.
struct SampleMeta {
  std::int64_t source_timestamp_ns = 0;  ///< writer's clock at write
  std::uint64_t sequence_number = 0;     ///< per writer, from 1, gaps mean losses
  std::array<std::uint8_t, 16> writer_guid{};
};

/// Called per sample; `bytes` is valid only during the call.
using BytesCallback = std::function<void(std::span<const std::uint8_t>, const SampleMeta&)>;

/// One DataReader. `participant` must outlive it; the destructor waits for a running
/// callback to return, so a callback must not destroy its own reader.
class BytesReader {
 public:
  /// Throws ConfigError for a topic/type clash (see Participant::AcquireTopic) and
  /// std::runtime_error when Fast DDS refuses the reader.
  BytesReader(Participant& participant, const std::string& topic_name, const std::string& type_name,
              const QosProfile& qos, BytesCallback callback,
              std::uint32_t max_payload_bytes = OctetTopicType::kDefaultMaxPayloadBytes);
  ~BytesReader();

  BytesReader(const BytesReader&) = delete;
  BytesReader& operator=(const BytesReader&) = delete;

  /// Samples handed to the callback.
  std::uint64_t received() const { return received_.load(std::memory_order_relaxed); }
  /// Samples whose payload failed to deserialize (never handed to the callback).
  std::uint64_t undecodable() const { return undecodable_.load(std::memory_order_relaxed); }
  /// Callbacks that threw.
  std::uint64_t callback_errors() const { return callback_errors_.load(std::memory_order_relaxed); }
  /// Writers currently matched.
  int matched_writers() const;

  /// Waits until at least `count` writers are matched; false on timeout.
  bool WaitForWriters(int count, std::chrono::milliseconds timeout) const;

 private:
  class Listener final : public eprosima::fastdds::dds::DataReaderListener {
   public:
    explicit Listener(BytesReader& owner) : owner_(owner) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
    void on_subscription_matched(
        eprosima::fastdds::dds::DataReader* reader,
        const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override;

   private:
    BytesReader& owner_;
  };

  void Drain(eprosima::fastdds::dds::DataReader* reader);

  Participant& participant_;
  BytesCallback callback_;
  int depth_;
  Listener listener_{*this};
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;

  std::mutex take_mutex_;
  bool closed_ = false;  // guarded by take_mutex_; set first thing in the destructor
  OctetSample sample_;   // guarded by take_mutex_

  mutable std::mutex match_mutex_;
  mutable std::condition_variable match_changed_;
  int matched_ = 0;  // guarded by match_mutex_

  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> undecodable_{0};
  std::atomic<std::uint64_t> callback_errors_{0};
};

}  // namespace vtp::dds
