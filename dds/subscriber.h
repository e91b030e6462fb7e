#pragma once
/// @file
/// The subscriber API for applications outside vtpipe: typed protobuf samples from a
/// vtpipe topic, with a callback.
///
/// ```cpp
/// #include "dds/subscriber.h"
/// #include "vtp/contact_set.pb.h"
///
/// vtp::dds::Subscriber<vtp::v1::ContactSet> contacts(
///     "vtp/left/contacts",
///     [](const vtp::v1::ContactSet& set, const vtp::dds::SampleMeta& meta) { ... },
///     {.transport = vtp::dds::Transport::kShm, .qos = "sensor"});
/// ```
///
/// `M` is a generated protobuf message of schemas/vtp; the DDS type name is "vtp::" plus
/// its message name (vtp.v1.ContactSet → "vtp::ContactSet", docs/schemas.md), so only writers
/// of that type match. The callback runs on a Fast DDS listener thread, one sample at a
/// time; the message it gets is valid only during the call (it lives on a reused arena).
/// A sample whose CDR envelope or protobuf bytes do not decode is counted in
/// undecodable() and never reaches the callback; an exception thrown by the callback is
/// counted in callback_errors(). The participant is the process's shared one for
/// (domain, transport) (participant_cache.h).
///
/// Link vtp::dds and the schemas library (vtp::schemas) that holds M.

#include <atomic>
#include <chrono>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>

#include <google/protobuf/arena.h>

#include "dds/bytes_reader.h"
#include "dds/octet_topic_type.h"
#include "dds/participant.h"
#include "dds/participant_cache.h"
#include "dds/qos_profile.h"

namespace vtp::dds {

struct SubscriberOptions {
  int domain_id = -1;  ///< -1: $VTP_DDS_DOMAIN, else 0
  Transport transport = Transport::kBoth;
  /// QoS profile name (qos_profile.h). `sensor` (best effort, volatile) matches writers
  /// of either profile; `state` also gets a reliable transient-local writer's history.
  std::string qos = "sensor";
  int depth = 16;  ///< reader history, keep last
  std::uint32_t max_payload_bytes = OctetTopicType::kDefaultMaxPayloadBytes;
  /// DDS Security files (security.h, docs/security.md); none set: unsecured. A missing,
  /// expired or mismatched file is a ConfigError naming it, thrown by the constructor.
  SecurityConfig security = {};
  /// Discovery servers, e.g. ParseDiscoveryServers("10.0.0.1:11811", "discovery")
  /// (discovery_server.h); none: multicast discovery.
  DiscoveryConfig discovery = {};
};

/// The DDS type name of protobuf message `M`: "vtp::" + its message name.
template <class M>
std::string DdsTypeNameOf() {
  return "vtp::" + std::string(M::descriptor()->name());
}

template <class M>
class Subscriber {
 public:
  using Callback = std::function<void(const M&, const SampleMeta&)>;

  /// Throws ConfigError for a bad option (qos, depth, domain) or a topic of another
  /// type in this process, std::runtime_error when Fast DDS refuses.
  Subscriber(const std::string& topic, Callback callback, const SubscriberOptions& options = {})
      : callback_(std::move(callback)),
        participant_(SharedParticipant({.domain_id = options.domain_id,
                                        .transport = options.transport,
                                        .name = "vtpipe_subscriber",
                                        .security = options.security,
                                        .discovery = options.discovery})) {
    reader_ = std::make_unique<BytesReader>(
        *participant_, topic, DdsTypeNameOf<M>(), QosProfileByName(options.qos, options.depth),
        [this](std::span<const std::uint8_t> bytes, const SampleMeta& meta) {
          OnBytes(bytes, meta);
        },
        options.max_payload_bytes);
  }

  ~Subscriber() { reader_.reset(); }  // stops callbacks before the members go

  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  static std::string dds_type_name() { return DdsTypeNameOf<M>(); }

  /// Samples handed to the callback.
  std::uint64_t received() const { return delivered_.load(std::memory_order_relaxed); }
  /// Samples skipped because their CDR envelope or protobuf bytes did not decode.
  std::uint64_t undecodable() const {
    return reader_->undecodable() + unparsable_.load(std::memory_order_relaxed);
  }
  /// Callbacks that threw.
  std::uint64_t callback_errors() const { return reader_->callback_errors(); }
  int matched_writers() const { return reader_->matched_writers(); }
  /// Waits until at least `count` writers are matched; false on timeout.
  bool WaitForWriters(int count, std::chrono::milliseconds timeout) const {
    return reader_->WaitForWriters(count, timeout);
  }

 private:
  // Parses onto an arena whose first block is arena_block_: protobuf's Clear() frees a
  // heap message's sub-messages (the header), so a reused heap message would allocate on
  // every sample; a message that fits the block allocates nothing.
  void OnBytes(std::span<const std::uint8_t> bytes, const SampleMeta& meta) {
    google::protobuf::ArenaOptions options;
    options.initial_block = arena_block_.get();
    options.initial_block_size = kArenaBlockBytes;
    google::protobuf::Arena arena(options);
    M* message = google::protobuf::Arena::CreateMessage<M>(&arena);
    if (bytes.size() > static_cast<std::size_t>(INT_MAX) ||
        !message->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
      unparsable_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    delivered_.fetch_add(1, std::memory_order_relaxed);
    callback_(*message, meta);
  }

  static constexpr std::size_t kArenaBlockBytes = 64 * 1024;

  Callback callback_;
  // Used on the listener thread only.
  std::unique_ptr<char[]> arena_block_ = std::make_unique<char[]>(kArenaBlockBytes);
  std::atomic<std::uint64_t> delivered_{0};
  std::atomic<std::uint64_t> unparsable_{0};
  std::shared_ptr<Participant> participant_;  // outlives reader_
  std::unique_ptr<BytesReader> reader_;
};

}  // namespace vtp::dds
