#pragma once
/// @file
/// ServerCore: the FoxgloveServer's state shared by the caller's threads and the I/O
/// thread (channels, clients, their send queues and counters), behind one mutex held
/// only for bookkeeping, never across socket I/O. No sockets here: a client's
/// connection gives it a `wake` callback that starts its writer on the I/O thread.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "view/foxglove_server.h"
#include "view/protocol.h"

namespace vtp::view {

/// One message in a client's send queue: a JSON text, or a binary header followed by
/// a shared body (the published payload, referenced by every client that queues it).
struct OutMessage {
  std::shared_ptr<const std::string> body;  ///< JSON text or payload; null for time
  std::array<unsigned char, protocol::kDataHeaderBytes> header{};
  std::uint8_t header_size = 0;
  bool text = false;
  bool data = false;      ///< message data: bounded by client_queue_bytes, droppable
  ChannelId channel = 0;  ///< message data only
  std::size_t payload_bytes() const { return data ? body->size() : 0; }
};

/// One WebSocket client. Every field is guarded by ServerCore's mutex except `wake`
/// and `remote`, which are set before the client is shared.
struct ClientState : std::enable_shared_from_this<ClientState> {
  std::string remote;
  std::function<void()> wake;  ///< posts the writer onto the I/O thread
  std::map<std::uint32_t, ChannelId> subscriptions;
  std::deque<OutMessage> queue;
  std::size_t queued_bytes = 0;  ///< data payload bytes queued or being written
  bool writing = true;           ///< a writer runs or is posted (true until the handshake)
  bool closed = false;
  std::uint64_t messages_sent = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t dropped = 0;
  std::map<ChannelId, ChannelDrops> drops;
};

/// Per-channel subscriber counts, read without a lock: grow-only chunks of atomics
/// indexed by channel id (ids are never reused).
class SubscriberCounts {
 public:
  static constexpr std::size_t kChunk = 256;
  static constexpr std::size_t kChunks = 256;
  static constexpr std::size_t kMaxChannels = kChunk * kChunks;

  ~SubscriberCounts();
  /// The counter of `id` (< kMaxChannels), allocated if new. Writers hold the core mutex.
  std::atomic<std::uint32_t>& At(ChannelId id);
  /// The count of `id`, 0 for ids never allocated.
  std::uint32_t Load(ChannelId id) const;

 private:
  std::array<std::atomic<std::atomic<std::uint32_t>*>, kChunks> chunks_{};
};

class ServerCore {
 public:
  explicit ServerCore(const ServerOptions& options);

  ChannelId Advertise(const ChannelSpec& spec);
  void Unadvertise(ChannelId channel);
  bool HasSubscribers(ChannelId channel) const { return counts_.Load(channel) > 0; }
  bool HasFullSubscriber() const;
  void Publish(ChannelId channel, std::uint64_t log_time_ns, std::string_view payload);
  void BroadcastTime(std::uint64_t time_ns);
  void BroadcastStatus(int level, const std::string& message);
  std::vector<ClientStats> Clients() const;
  std::uint64_t total_dropped() const;
  std::uint64_t total_connections() const;

  // The I/O thread's side.
  /// Whether another client may connect (max_clients).
  bool HasRoom() const;
  /// A new client with serverInfo and advertise queued; its writer is held until the
  /// connection calls NextToSend the first time (after the handshake).
  std::shared_ptr<ClientState> AddClient(std::string remote, std::function<void()> wake);
  /// Ends a client's subscriptions and forgets it. Idempotent.
  void RemoveClient(const std::shared_ptr<ClientState>& client);
  /// A text frame from the client: subscribe / unsubscribe, or a status error back.
  void HandleText(ClientState& client, std::string_view text);
  /// A binary frame from the client (client publish is not offered): a status error.
  void HandleBinary(ClientState& client);
  /// Moves the next message to send into `out`; false, the writer now idle, when none.
  bool NextToSend(ClientState& client, OutMessage& out);
  /// `message` (from NextToSend) is written.
  void Sent(ClientState& client, const OutMessage& message);
  /// Stop: every client closed and forgotten, later calls no-ops until Resume.
  void Shutdown();
  void Resume();

 private:
  struct Subscriber {
    ClientState* client;
    std::uint32_t subscription;
  };
  struct Channel {
    ChannelSpec spec;
    std::vector<Subscriber> subscribers;
  };
  using Wakes = std::vector<std::shared_ptr<ClientState>>;

  /// Queues a control message (never dropped); the caller wakes `wakes` after unlocking.
  static void QueueControl(ClientState& client, std::shared_ptr<const std::string> text,
                           Wakes& wakes);
  static void Wake(const Wakes& wakes);
  void BroadcastControl(std::shared_ptr<const std::string> text);
  void EndSubscriptionLocked(ClientState& client, std::uint32_t subscription, ChannelId channel);

  const ServerOptions& options_;
  const std::string session_id_;
  mutable std::mutex mutex_;
  bool running_ = true;
  ChannelId next_channel_ = 1;
  std::map<ChannelId, Channel> channels_;
  std::vector<std::shared_ptr<ClientState>> clients_;
  SubscriberCounts counts_;
  std::uint64_t total_dropped_ = 0;
  std::uint64_t total_connections_ = 0;
};

}  // namespace vtp::view
