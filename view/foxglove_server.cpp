#include "view/foxglove_server.h"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <charconv>
#include <chrono>
#include <future>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>

#include "view/client_session.h"
#include "view/server_core.h"

namespace vtp::view {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {
/// How long Stop waits for WebSocket close handshakes before closing the sockets.
constexpr std::chrono::milliseconds kCloseGrace(500);
}  // namespace

class FoxgloveServer::Impl {
 public:
  explicit Impl(ServerOptions options)
      : options_(std::move(options)), core_(options_), connections_(io_, options_, core_) {}

  ~Impl() { Stop(); }

  void Start() {
    std::lock_guard lock(lifecycle_);
    if (thread_.joinable()) return;
    const std::string where = options_.address + ":" + std::to_string(options_.port);
    boost::system::error_code ec;
    const auto address = asio::ip::make_address(options_.address, ec);
    if (ec) throw std::runtime_error("cannot listen on " + where + ": not an IP address");
    const tcp::endpoint endpoint(address, options_.port);
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) {
      boost::system::error_code ignored;
      acceptor_.close(ignored);
      throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
    }
    port_ = acceptor_.local_endpoint().port();
    core_.Resume();
    Accept();
    io_.restart();
    thread_ = std::thread([this] { io_.run(); });
  }

  void Stop() {
    std::lock_guard lock(lifecycle_);
    if (!thread_.joinable()) return;
    core_.Shutdown();  // publishers stop queueing and waking from here
    asio::post(io_, [this] {
      boost::system::error_code ignored;
      acceptor_.close(ignored);
      connections_.CloseAll(kCloseGrace);
    });
    thread_.join();  // returns once every connection and the acceptor are closed
  }

  std::uint16_t port() const { return port_; }
  std::string url() const {
    const bool v6 = options_.address.find(':') != std::string::npos;
    return "ws://" + (v6 ? "[" + options_.address + "]" : options_.address) + ":" +
           std::to_string(port_);
  }
  ServerCore& core() { return core_; }
  const ServerCore& core() const { return core_; }

 private:
  void Accept() {
    acceptor_.async_accept(io_, [this](boost::system::error_code ec, tcp::socket socket) {
      if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
      if (!ec) connections_.Start(std::move(socket));
      Accept();
    });
  }

  const ServerOptions options_;
  ServerCore core_;
  asio::io_context io_;
  tcp::acceptor acceptor_{io_};
  Connections connections_;
  std::mutex lifecycle_;
  std::thread thread_;
  std::uint16_t port_ = 0;
};

FoxgloveServer::FoxgloveServer(ServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
FoxgloveServer::~FoxgloveServer() = default;

void FoxgloveServer::Start() { impl_->Start(); }
void FoxgloveServer::Stop() { impl_->Stop(); }
std::uint16_t FoxgloveServer::port() const { return impl_->port(); }
std::string FoxgloveServer::url() const { return impl_->url(); }
ChannelId FoxgloveServer::Advertise(const ChannelSpec& spec) {
  return impl_->core().Advertise(spec);
}
void FoxgloveServer::Unadvertise(ChannelId channel) { impl_->core().Unadvertise(channel); }
bool FoxgloveServer::HasSubscribers(ChannelId channel) const {
  return impl_->core().HasSubscribers(channel);
}
bool FoxgloveServer::HasFullSubscriber() const { return impl_->core().HasFullSubscriber(); }
void FoxgloveServer::Publish(ChannelId channel, std::uint64_t log_time_ns,
                             std::string_view payload) {
  impl_->core().Publish(channel, log_time_ns, payload);
}
void FoxgloveServer::BroadcastTime(std::uint64_t time_ns) { impl_->core().BroadcastTime(time_ns); }
void FoxgloveServer::BroadcastStatus(int level, const std::string& message) {
  impl_->core().BroadcastStatus(level, message);
}
std::vector<ClientStats> FoxgloveServer::Clients() const { return impl_->core().Clients(); }
std::uint64_t FoxgloveServer::total_dropped() const { return impl_->core().total_dropped(); }
std::uint64_t FoxgloveServer::total_connections() const {
  return impl_->core().total_connections();
}

void ParseListenAddress(std::string_view text, std::string& address, std::uint16_t& port) {
  const auto fail = [&]() -> void {
    throw std::invalid_argument("not a listen address (\"host:port\", \":port\" or \"port\"): \"" +
                                std::string(text) + "\"");
  };
  const auto colon = text.rfind(':');
  std::string_view host =
      colon == std::string_view::npos ? std::string_view() : text.substr(0, colon);
  const std::string_view digits = colon == std::string_view::npos ? text : text.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);  // [::1]:8765
  }
  unsigned value = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size() ||
      value > 65535) {
    fail();
  }
  std::string chosen = host.empty() || host == "localhost" ? "127.0.0.1" : std::string(host);
  boost::system::error_code ec;
  asio::ip::make_address(chosen, ec);
  if (ec) fail();
  address = std::move(chosen);
  port = static_cast<std::uint16_t>(value);
}

}  // namespace vtp::view
