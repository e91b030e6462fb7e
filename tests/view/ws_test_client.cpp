#include "tests/view/ws_test_client.h"

#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <thread>

namespace vtp::view::testing {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

std::uint64_t LittleEndian(const std::string& bytes, std::size_t at, std::size_t n) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < n; ++i) {
    value |= std::uint64_t{static_cast<unsigned char>(bytes[at + i])} << (8 * i);
  }
  return value;
}

tcp::endpoint Loopback(std::uint16_t port) {
  return tcp::endpoint(asio::ip::make_address("127.0.0.1"), port);
}

}  // namespace

std::optional<DataMessage> ParseData(const WsMessage& message) {
  if (!message.binary || message.data.size() < 13 || message.data[0] != 0x01) {
    ADD_FAILURE() << "not message data: binary=" << message.binary << " size "
                  << message.data.size();
    return std::nullopt;
  }
  DataMessage data;
  data.subscription = static_cast<std::uint32_t>(LittleEndian(message.data, 1, 4));
  data.log_time_ns = LittleEndian(message.data, 5, 8);
  data.payload = message.data.substr(13);
  return data;
}

HttpReply HttpGet(std::uint16_t port, const std::string& target) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect(Loopback(port));
  http::request<http::empty_body> request(http::verb::get, target, 11);
  request.set(http::field::host, "127.0.0.1");
  request.keep_alive(false);
  http::write(socket, request);
  beast::flat_buffer buffer;
  http::response<http::string_body> response;
  http::read(socket, buffer, response);
  return {static_cast<int>(response.result_int()), std::string(response[http::field::content_type]),
          response.body()};
}

HttpReply TryUpgrade(std::uint16_t port, const std::string& subprotocol) {
  // By hand, to see the response of a refused upgrade.
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect(Loopback(port));
  http::request<http::empty_body> request(http::verb::get, "/", 11);
  request.set(http::field::host, "127.0.0.1");
  request.set(http::field::connection, "Upgrade");
  request.set(http::field::upgrade, "websocket");
  request.set(http::field::sec_websocket_version, "13");
  request.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  if (!subprotocol.empty()) request.set(http::field::sec_websocket_protocol, subprotocol);
  http::write(socket, request);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.skip(false);
  beast::error_code ec;
  http::read_header(socket, buffer, parser, ec);
  if (ec) return {};
  const auto& response = parser.get();
  HttpReply reply{static_cast<int>(response.result_int()),
                  std::string(response[http::field::sec_websocket_protocol]), ""};
  if (reply.status != 101) {
    http::read(socket, buffer, parser, ec);
    reply.body = parser.get().body();
  }
  return reply;
}

bool WaitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

struct WsClient::Impl {
  asio::io_context io;
  websocket::stream<tcp::socket> ws{io};
  std::string subprotocol;
  beast::error_code last_error;
  bool timed_out = false;
};

WsClient::WsClient(std::uint16_t port, int receive_buffer) : impl_(std::make_unique<Impl>()) {
  auto& socket = impl_->ws.next_layer();
  socket.open(tcp::v4());
  if (receive_buffer > 0) socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer));
  socket.connect(Loopback(port));
  impl_->ws.set_option(websocket::stream_base::decorator([](websocket::request_type& r) {
    r.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1");
  }));
  impl_->ws.read_message_max(512u << 20);
  websocket::response_type response;
  impl_->ws.handshake(response, "127.0.0.1", "/");
  impl_->subprotocol = std::string(response[http::field::sec_websocket_protocol]);
}

WsClient::~WsClient() {
  beast::error_code ec;
  impl_->ws.next_layer().close(ec);
}

std::string WsClient::subprotocol() const { return impl_->subprotocol; }

std::string WsClient::local() const {
  const auto endpoint = impl_->ws.next_layer().local_endpoint();
  return endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

void WsClient::SendText(const std::string& text) {
  impl_->ws.text(true);
  impl_->ws.write(asio::buffer(text));
}

void WsClient::SendBinary(const std::string& bytes) {
  impl_->ws.binary(true);
  impl_->ws.write(asio::buffer(bytes));
}

void WsClient::WriteRaw(const std::string& bytes) {
  asio::write(impl_->ws.next_layer(), asio::buffer(bytes));
}

void WsClient::DropSocket(bool reset) {
  auto& socket = impl_->ws.next_layer();
  beast::error_code ec;
  if (reset) socket.set_option(asio::socket_base::linger(true, 0), ec);
  socket.close(ec);
}

std::optional<WsMessage> WsClient::Read(std::chrono::milliseconds timeout) {
  beast::flat_buffer buffer;
  bool done = false;
  beast::error_code error;
  impl_->ws.async_read(buffer, [&](beast::error_code ec, std::size_t) {
    error = ec;
    done = true;
  });
  impl_->io.restart();
  impl_->io.run_for(timeout);
  impl_->timed_out = !done;
  if (!done) {
    beast::error_code ignored;
    impl_->ws.next_layer().cancel(ignored);
    impl_->io.restart();
    impl_->io.run();
    return std::nullopt;
  }
  impl_->last_error = error;
  if (error) return std::nullopt;
  return WsMessage{impl_->ws.got_binary(), beast::buffers_to_string(buffer.data())};
}

nlohmann::json WsClient::ReadJson(std::chrono::milliseconds timeout) {
  const auto message = Read(timeout);
  if (!message || message->binary) {
    ADD_FAILURE() << "expected a text message";
    return nullptr;
  }
  return nlohmann::json::parse(message->data);
}

nlohmann::json WsClient::ReadOp(const std::string& op, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto message = Read(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!message) break;
    if (message->binary) continue;
    auto json = nlohmann::json::parse(message->data);
    if (json.value("op", "") == op) return json;
  }
  ADD_FAILURE() << "no \"" << op << "\" message";
  return nullptr;
}

std::optional<DataMessage> WsClient::ReadData(std::chrono::milliseconds timeout) {
  const auto message = Read(timeout);
  if (!message) {
    ADD_FAILURE() << "no message data (" << impl_->last_error.message() << ")";
    return std::nullopt;
  }
  return ParseData(*message);
}

int WsClient::close_code() const { return static_cast<int>(impl_->ws.reason().code); }

bool WsClient::ended() const { return !impl_->timed_out && impl_->last_error; }

void WsClient::Subscribe(std::uint32_t subscription, std::uint32_t channel) {
  SendJson(
      {{"op", "subscribe"},
       {"subscriptions", nlohmann::json::array({{{"id", subscription}, {"channelId", channel}}})}});
}

}  // namespace vtp::view::testing
