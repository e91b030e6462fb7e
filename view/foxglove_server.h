#pragma once
/// @file
/// FoxgloveServer: an HTTP + WebSocket server speaking `foxglove.websocket.v1` (the
/// Foxglove WebSocket protocol) on one port, on Boost.Beast with nlohmann-json for the
/// JSON control messages. It knows nothing of stages or payloads: callers advertise
/// channels (topic, encoding, schema) and publish serialized messages on them.
///
/// Threads: one I/O thread of its own runs every socket. Publish, Advertise and the
/// other calls are thread-safe and never wait for the network: Publish copies the
/// payload once, appends a reference to it to each subscribed client's bounded send
/// queue, and returns; what does not fit is dropped and counted per client and channel.
/// A slow or stalled client therefore costs the publisher one short lock and a copy.
///
/// The protocol as its spec defines it: the `foxglove.websocket.v1` subprotocol is
/// required in the handshake (a WebSocket upgrade without it gets HTTP 400);
/// `serverInfo` with the `time` capability first, then `advertise` of every channel;
/// the client's `subscribe` / `unsubscribe`; binary message data (opcode 0x01,
/// subscription id u32 LE, log time ns u64 LE, payload) and time (0x02, u64 LE);
/// `status` messages (level 0 info, 1 warning, 2 error) for anything wrong the client
/// sent: malformed JSON, an unknown op, a subscription to an unknown channel, a reused
/// subscription id, an unknown subscription id. A frame above max_message_bytes closes
/// the connection (close code 1009). Plain HTTP GET requests are answered from `files`
/// (404 otherwise), so the built-in page is served on the same port.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vtp::view {

/// One file served over HTTP GET.
struct StaticFile {
  std::string content_type;  ///< e.g. "text/html; charset=utf-8"
  std::string body;
};

struct ServerOptions {
  std::string address = "127.0.0.1";            ///< address to bind; loopback unless told otherwise
  std::uint16_t port = 8765;                    ///< 0: any free port (port() tells which)
  std::string name = "vtpipe";                  ///< serverInfo.name
  std::map<std::string, std::string> metadata;  ///< serverInfo.metadata (graph, clock)
  std::size_t client_queue_bytes = 16u << 20;   ///< per-client send queue bound, payload bytes
  std::size_t max_message_bytes = 1u << 20;     ///< largest frame a client may send
  std::size_t max_clients = 64;                 ///< further connections are refused (HTTP 503)
  std::map<std::string, StaticFile> files;      ///< HTTP GET path ("/", "/app.js") -> file
};

/// One channel as advertised: `schema` is raw bytes (for `protobuf`, a serialized
/// google.protobuf.FileDescriptorSet); the server base64-encodes it on the wire.
struct ChannelSpec {
  std::string topic;                         ///< e.g. "/left_slip/contacts"
  std::string encoding = "protobuf";         ///< message encoding: "protobuf" or "json"
  std::string schema_name;                   ///< e.g. "vtp.v1.ContactSet"
  std::string schema;                        ///< schema bytes (protobuf) or JSON schema text
  std::string schema_encoding = "protobuf";  ///< "protobuf" or "jsonschema"
};

using ChannelId = std::uint32_t;

/// Drops of one client on one channel.
struct ChannelDrops {
  std::string topic;
  std::uint64_t dropped = 0;
};

/// What one connected client has been sent (a snapshot).
struct ClientStats {
  std::string remote;               ///< "address:port"
  std::uint64_t messages_sent = 0;  ///< message-data frames written to the socket
  std::uint64_t bytes_sent = 0;     ///< their payload bytes
  std::uint64_t dropped = 0;        ///< message-data frames dropped on a full queue, all channels
  std::size_t queued_bytes = 0;     ///< payload bytes waiting in its send queue now
  std::size_t subscriptions = 0;
  std::vector<ChannelDrops> drops;  ///< per channel, channels with drops only
};

class FoxgloveServer {
 public:
  explicit FoxgloveServer(ServerOptions options);
  /// Stops (closing every connection) if running.
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// Binds and starts the I/O thread. Throws std::runtime_error naming the address
  /// (e.g. "cannot listen on 127.0.0.1:8765: Address already in use").
  void Start();
  /// Closes every connection and joins the I/O thread. Idempotent.
  void Stop();
  /// The bound port (after Start; the chosen one when options.port was 0).
  std::uint16_t port() const;
  /// "ws://address:port" (after Start).
  std::string url() const;

  /// Adds a channel and advertises it to every connected client (and to each client
  /// that connects later). A channel with the same topic and schema name as an existing
  /// one returns the existing id.
  ChannelId Advertise(const ChannelSpec& spec);
  /// Removes a channel: connected clients get `unadvertise`, their subscriptions to it end.
  void Unadvertise(ChannelId channel);

  /// Whether any client subscribes to `channel` now (one atomic load): callers skip
  /// encoding messages nobody wants.
  bool HasSubscribers(ChannelId channel) const;
  /// Whether some client subscribes to every advertised channel (for callers that
  /// wait for a client before their data starts).
  bool HasFullSubscriber() const;

  /// Sends `payload` as message data on `channel` to each subscribed client (log time
  /// `log_time_ns`, ns since the Unix epoch). Never blocks on the network; a client
  /// whose queue cannot take it drops it (counted). Unknown channels are ignored.
  void Publish(ChannelId channel, std::uint64_t log_time_ns, std::string_view payload);
  /// A time message (the `time` capability) to every client.
  void BroadcastTime(std::uint64_t time_ns);
  /// A status message to every client (level 0 info, 1 warning, 2 error).
  void BroadcastStatus(int level, const std::string& message);

  /// Connected clients now.
  std::vector<ClientStats> Clients() const;
  /// Message-data frames dropped over the server's life, all clients (incl. gone ones).
  std::uint64_t total_dropped() const;
  /// Connections accepted over the server's life.
  std::uint64_t total_connections() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// "127.0.0.1:8765", "8765", ":8765" or "0.0.0.0:9000" into address and port (a bare
/// port binds loopback). Throws std::invalid_argument naming the text otherwise.
void ParseListenAddress(std::string_view text, std::string& address, std::uint16_t& port);

}  // namespace vtp::view
