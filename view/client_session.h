#pragma once
/// @file
/// The connections of a FoxgloveServer, on its I/O thread: each reads HTTP requests
/// (files, or the WebSocket upgrade) and, once upgraded, reads the client's frames and
/// writes its send queue (ServerCore) one message at a time.

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <map>
#include <memory>

#include "view/foxglove_server.h"
#include "view/server_core.h"

namespace vtp::view {

class Connection;

/// Every open connection. Used on the I/O thread only.
class Connections {
 public:
  Connections(boost::asio::io_context& io, const ServerOptions& options, ServerCore& core);
  ~Connections();

  /// Serves a new connection.
  void Start(boost::asio::ip::tcp::socket socket);
  /// Closes every connection: a WebSocket close where the client's writer is idle, the
  /// socket otherwise and for all that remain after `grace`.
  void CloseAll(std::chrono::milliseconds grace);

  const ServerOptions& options() const { return options_; }
  ServerCore& core() { return core_; }
  void Forget(std::uint64_t id);

 private:
  const ServerOptions& options_;
  ServerCore& core_;
  boost::asio::steady_timer grace_timer_;
  bool closing_ = false;
  std::uint64_t next_id_ = 1;
  std::map<std::uint64_t, std::weak_ptr<Connection>> open_;
};

}  // namespace vtp::view
