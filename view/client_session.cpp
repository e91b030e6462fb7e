#include "view/client_session.h"

#include <array>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <optional>
#include <string>
#include <utility>

namespace vtp::view {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {
constexpr auto kHttpTimeout = std::chrono::seconds(30);
constexpr std::size_t kHttpBodyLimit = 64 << 10;
}  // namespace

class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket socket, Connections& owner, std::uint64_t id)
      : stream_(std::move(socket)), owner_(owner), id_(id) {
    beast::error_code ec;
    const auto endpoint = stream_.socket().remote_endpoint(ec);
    if (!ec) remote_ = endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
  }

  void Run() { ReadRequest(); }

  /// A WebSocket close if nothing is being written, else the socket closed.
  void Shutdown() {
    if (!ws_ || writing_ || closing_) return Abort();
    closing_ = true;
    ws_->async_close(websocket::close_code::going_away,
                     [self = shared_from_this()](beast::error_code) { self->Abort(); });
  }

  void Abort() {
    beast::error_code ec;
    if (ws_) {
      beast::get_lowest_layer(*ws_).socket().close(ec);
    } else {
      stream_.socket().close(ec);
    }
  }

 private:
  void ReadRequest() {
    parser_.emplace();
    parser_->body_limit(kHttpBodyLimit);
    stream_.expires_after(kHttpTimeout);
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRequest(ec); });
  }

  void OnRequest(beast::error_code ec) {
    if (ec) return Finish();
    const auto& request = parser_->get();
    if (websocket::is_upgrade(request)) {
      const auto offered = request[http::field::sec_websocket_protocol];
      if (!protocol::OffersSubprotocol({offered.data(), offered.size()})) {
        return Respond(http::status::bad_request, "text/plain",
                       "a WebSocket client must offer the subprotocol " +
                           std::string(protocol::kSubprotocol) + "\n",
                       false);
      }
      if (!owner_.core().HasRoom()) {
        return Respond(
            http::status::service_unavailable, "text/plain",
            "too many clients (at most " + std::to_string(owner_.options().max_clients) + ")\n",
            false);
      }
      return Upgrade();
    }
    if (request.method() != http::verb::get) {
      return Respond(http::status::method_not_allowed, "text/plain", "only GET is served\n",
                     request.keep_alive());
    }
    std::string path(request.target());
    path = path.substr(0, path.find_first_of("?#"));
    const auto& files = owner_.options().files;
    const auto file = files.find(path);
    if (file == files.end()) {
      return Respond(http::status::not_found, "text/plain", "not found: " + path + "\n",
                     request.keep_alive());
    }
    Respond(http::status::ok, file->second.content_type, file->second.body, request.keep_alive());
  }

  void Respond(http::status status, const std::string& type, std::string body, bool keep_alive) {
    response_ =
        std::make_shared<http::response<http::string_body>>(status, parser_->get().version());
    response_->set(http::field::server, "vtpipe");
    response_->set(http::field::content_type, type);
    response_->keep_alive(keep_alive);
    response_->body() = std::move(body);
    response_->prepare_payload();
    http::async_write(stream_, *response_,
                      [self = shared_from_this(), keep_alive](beast::error_code ec, std::size_t) {
                        if (ec) return self->Finish();
                        if (keep_alive) return self->ReadRequest();
                        beast::error_code ignored;
                        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                        self->Finish();
                      });
  }

  void Upgrade() {
    auto request = parser_->release();
    stream_.expires_never();  // the WebSocket stream's own timeouts apply from here
    ws_.emplace(std::move(stream_));
    ws_->set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_->set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
      response.set(http::field::server, "vtpipe");
      response.set(
          http::field::sec_websocket_protocol,
          beast::string_view(protocol::kSubprotocol.data(), protocol::kSubprotocol.size()));
    }));
    ws_->read_message_max(owner_.options().max_message_bytes);
    ws_->auto_fragment(false);
    std::weak_ptr<Connection> weak = weak_from_this();
    auto executor = ws_->get_executor();
    client_ = owner_.core().AddClient(remote_, [weak, executor] {
      asio::post(executor, [weak] {
        if (auto self = weak.lock()) self->WriteNext();
      });
    });
    writing_ = true;  // nothing goes out before the handshake's response
    ws_->async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      self->writing_ = false;
      if (ec) return self->Finish();
      self->ReadFrame();
      self->WriteNext();
    });
  }

  void ReadFrame() {
    ws_->async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->OnFrame(ec);
    });
  }

  void OnFrame(beast::error_code ec) {
    // Closed, reset, a frame too big (Beast has sent close 1009) or the server stopping.
    if (ec) return Finish();
    if (ws_->got_text()) {
      const auto data = buffer_.cdata();
      owner_.core().HandleText(
          *client_, std::string_view(static_cast<const char*>(data.data()), data.size()));
    } else {
      owner_.core().HandleBinary(*client_);
    }
    buffer_.consume(buffer_.size());
    ReadFrame();
  }

  void WriteNext() {
    if (writing_ || closing_ || !client_) return;
    if (!owner_.core().NextToSend(*client_, sending_)) return;
    writing_ = true;
    auto done = [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) {
        self->Abort();  // the read fails too and finishes the connection
        return;
      }
      self->owner_.core().Sent(*self->client_, self->sending_);
      self->sending_ = OutMessage();
      self->WriteNext();
    };
    if (sending_.text) {
      ws_->text(true);
      ws_->async_write(asio::buffer(*sending_.body), std::move(done));
      return;
    }
    ws_->binary(true);
    // Header and payload as one message, the payload not copied.
    const std::array<asio::const_buffer, 2> buffers{
        asio::buffer(sending_.header.data(), sending_.header_size),
        sending_.body ? asio::buffer(*sending_.body) : asio::const_buffer()};
    ws_->async_write(buffers, std::move(done));
  }

  void Finish() {
    if (finished_) return;
    finished_ = true;
    Abort();
    if (client_) owner_.core().RemoveClient(client_);
    owner_.Forget(id_);
  }

  beast::tcp_stream stream_;  // the HTTP phase; moved into ws_ on the upgrade
  std::optional<websocket::stream<beast::tcp_stream>> ws_;
  Connections& owner_;
  const std::uint64_t id_;
  std::string remote_ = "?";
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<http::response<http::string_body>> response_;
  std::shared_ptr<ClientState> client_;
  OutMessage sending_;
  bool writing_ = false;
  bool closing_ = false;
  bool finished_ = false;
};

Connections::Connections(asio::io_context& io, const ServerOptions& options, ServerCore& core)
    : options_(options), core_(core), grace_timer_(io) {}

Connections::~Connections() = default;

void Connections::Start(tcp::socket socket) {
  const std::uint64_t id = next_id_++;
  auto connection = std::make_shared<Connection>(std::move(socket), *this, id);
  open_[id] = connection;
  closing_ = false;
  connection->Run();
}

void Connections::CloseAll(std::chrono::milliseconds grace) {
  closing_ = true;
  const auto open = open_;  // Shutdown may Forget
  for (const auto& [id, weak] : open) {
    if (auto connection = weak.lock()) connection->Shutdown();
  }
  if (open_.empty()) return;
  grace_timer_.expires_after(grace);
  grace_timer_.async_wait([this](beast::error_code ec) {
    if (ec) return;
    const auto left = open_;
    for (const auto& [id, weak] : left) {
      if (auto connection = weak.lock()) connection->Abort();
    }
  });
}

void Connections::Forget(std::uint64_t id) {
  open_.erase(id);
  if (closing_ && open_.empty()) grace_timer_.cancel();
}

}  // namespace vtp::view
