#pragma once
// A blocking WebSocket / HTTP client for the FoxgloveServer tests (Beast stays in its .cpp),
// and helpers to wait on conditions and to decode the server's binary messages.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace vtp::view::testing {

using namespace std::chrono_literals;

struct WsMessage {
  bool binary = false;
  std::string data;
};

/// Message data (opcode 0x01) decoded.
struct DataMessage {
  std::uint32_t subscription = 0;
  std::uint64_t log_time_ns = 0;
  std::string payload;
};
/// Decodes message data; fails the test (ADD_FAILURE) and returns nullopt otherwise.
std::optional<DataMessage> ParseData(const WsMessage& message);

struct HttpReply {
  int status = 0;
  std::string content_type;
  std::string body;
};
/// GET `target` on 127.0.0.1:port, Connection: close.
HttpReply HttpGet(std::uint16_t port, const std::string& target);
/// A WebSocket upgrade offering `subprotocol` (none if empty): the response's status
/// (101 on success) and its Sec-WebSocket-Protocol.
HttpReply TryUpgrade(std::uint16_t port, const std::string& subprotocol);

/// Polls `condition` until it holds or `timeout` passes; whether it held.
bool WaitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout = 10s);

class WsClient {
 public:
  /// Connects to 127.0.0.1:port and handshakes offering foxglove.websocket.v1; throws
  /// on failure. `receive_buffer` > 0 sets SO_RCVBUF first (a stalled client that
  /// should absorb little).
  explicit WsClient(std::uint16_t port, int receive_buffer = 0);
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  /// The negotiated subprotocol.
  std::string subprotocol() const;
  /// "127.0.0.1:port" of this end (the server's ClientStats::remote).
  std::string local() const;

  void SendText(const std::string& text);
  void SendJson(const nlohmann::json& message) { SendText(message.dump()); }
  void SendBinary(const std::string& bytes);
  /// Writes bytes on the TCP socket directly (a hand-made, e.g. partial, frame).
  void WriteRaw(const std::string& bytes);
  /// Closes the TCP socket without a WebSocket close; `reset`: with RST (linger 0).
  void DropSocket(bool reset);

  /// The next message, or nullopt on timeout, close or error (then see close_code()).
  std::optional<WsMessage> Read(std::chrono::milliseconds timeout = 10s);
  /// The next text message as JSON (fails the test on a binary one or none).
  nlohmann::json ReadJson(std::chrono::milliseconds timeout = 10s);
  /// Reads until a text message with this op (skipping others); null on none.
  nlohmann::json ReadOp(const std::string& op, std::chrono::milliseconds timeout = 10s);
  /// The next message must be message data.
  std::optional<DataMessage> ReadData(std::chrono::milliseconds timeout = 10s);

  /// The close code the server sent (0 if none), after Read returned nullopt.
  int close_code() const;
  /// Whether the last Read failed because the connection ended (not a timeout).
  bool ended() const;
  /// Subscribes (subscribe op) and reads nothing.
  void Subscribe(std::uint32_t subscription, std::uint32_t channel);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vtp::view::testing
