// A foxglove.websocket.v1 client that only drains: it connects, subscribes to every
// advertised channel (or to those whose schemaName starts with --schema-prefix), reads
// frames as fast as the socket gives them and counts the message-data frames (opcode
// 0x01) and their payload bytes, without decoding them; --uncounted-topic is subscribed
// but not counted. It stops after --duration-s, after --idle-stop-s without a message
// (once one came), or when the server closes, and prints one JSON line. Rates are over the span
// from the first message to the last.
//
//   ws_drain_client --url ws://127.0.0.1:8765 [--duration-s 5] [--idle-stop-s 2]
//                   [--schema-prefix vtp.v1.] [--uncounted-topic /vtp/stats]
//
// The cheap reader of bench/view_bench.py: a client whose own CPU stays small, so that
// what is measured is the server.
#include <sys/socket.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
  std::string host = "127.0.0.1";
  std::string port = "8765";
  std::string url;
  double duration_s = 5;
  double idle_stop_s = 2;
  std::string schema_prefix;
  std::string uncounted_topic;
};

[[noreturn]] void Usage(const std::string& why) {
  std::cerr << "ws_drain_client: " << why
            << "\nusage: ws_drain_client --url ws://HOST:PORT [--duration-s 5] "
               "[--idle-stop-s 2] [--schema-prefix PREFIX] [--uncounted-topic TOPIC]\n";
  std::exit(2);
}

Args ParseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (i + 1 >= argc) Usage(key + " needs a value");
    const std::string value = argv[++i];
    if (key == "--url")
      a.url = value;
    else if (key == "--duration-s")
      a.duration_s = std::stod(value);
    else if (key == "--idle-stop-s")
      a.idle_stop_s = std::stod(value);
    else if (key == "--schema-prefix")
      a.schema_prefix = value;
    else if (key == "--uncounted-topic")
      a.uncounted_topic = value;
    else
      Usage("unknown argument " + key);
  }
  const std::string scheme = "ws://";
  if (a.url.rfind(scheme, 0) != 0) Usage("--url ws://HOST:PORT is required");
  const std::string rest = a.url.substr(scheme.size());
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos) Usage("--url needs a port");
  a.host = rest.substr(0, colon);
  a.port = rest.substr(colon + 1);
  if (const auto slash = a.port.find('/'); slash != std::string::npos) a.port.resize(slash);
  return a;
}

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Counters the reader writes and the watcher reads.
struct Counts {
  std::atomic<std::uint64_t> messages{0};
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::int64_t> first_ns{0};  // steady clock, 0: no message yet
  std::atomic<std::int64_t> last_ns{0};
};

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = ParseArgs(argc, argv);
  asio::io_context io;
  websocket::stream<tcp::socket> ws(io);
  try {
    tcp::resolver resolver(io);
    asio::connect(ws.next_layer(), resolver.resolve(args.host, args.port));
    ws.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
      req.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws.read_message_max(std::uint64_t{1} << 30);
    ws.handshake(args.host + ":" + args.port, "/");
  } catch (const std::exception& e) {
    std::cerr << "ws_drain_client: " << args.url << ": " << e.what() << "\n";
    return 1;
  }

  Counts counts;
  std::string server, stop = "closed";
  std::set<std::uint64_t> subscribed;  // channel ids
  std::atomic<bool> done{false};
  const int fd = ws.next_layer().native_handle();
  // The watcher ends the run by shutting the socket down, which ends the blocking read.
  std::thread watcher([&] {
    const auto start = Clock::now();
    while (!done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      const std::int64_t last = counts.last_ns.load(std::memory_order_relaxed);
      const bool idle =
          args.idle_stop_s > 0 && last != 0 && (NowNs() - last) * 1e-9 >= args.idle_stop_s;
      const bool over = Seconds(Clock::now() - start) >= args.duration_s;
      if (idle || over) {
        stop = idle ? "idle" : "duration";
        done = true;
        ::shutdown(fd, SHUT_RDWR);
      }
    }
  });

  beast::flat_buffer buffer;
  std::uint32_t next_subscription = 1;
  std::uint32_t uncounted = 0;  // subscription id of --uncounted-topic, 0: none
  std::uint64_t local_messages = 0, local_bytes = 0;
  beast::error_code ec;
  while (!done.load(std::memory_order_relaxed)) {
    buffer.clear();
    ws.read(buffer, ec);
    if (ec) break;
    const auto* data = static_cast<const unsigned char*>(buffer.data().data());
    const std::size_t size = buffer.size();
    if (ws.got_binary()) {
      const std::uint32_t subscription =
          size >= 5 ? data[1] | data[2] << 8 | data[3] << 16 | std::uint32_t{data[4]} << 24 : 0;
      if (size >= 13 && data[0] == 0x01 && (uncounted == 0 || subscription != uncounted)) {
        const std::int64_t now = NowNs();
        if (local_messages == 0) counts.first_ns.store(now);
        ++local_messages;
        local_bytes += size - 13;
        counts.messages.store(local_messages, std::memory_order_relaxed);
        counts.bytes.store(local_bytes, std::memory_order_relaxed);
        counts.last_ns.store(now, std::memory_order_relaxed);
      }
      continue;
    }
    const auto msg = nlohmann::json::parse(
        std::string_view(reinterpret_cast<const char*>(data), size), nullptr, false);
    if (msg.is_discarded() || !msg.contains("op")) continue;
    if (msg["op"] == "serverInfo") server = msg.value("name", "");
    if (msg["op"] != "advertise") continue;
    nlohmann::json subscriptions = nlohmann::json::array();
    for (const auto& channel : msg["channels"]) {
      const std::uint64_t id = channel["id"];
      const std::string schema = channel.value("schemaName", "");
      const bool counted = channel.value("topic", "") != args.uncounted_topic;
      if ((counted && schema.rfind(args.schema_prefix, 0) != 0) || !subscribed.insert(id).second) {
        continue;
      }
      if (!counted) uncounted = next_subscription;
      subscriptions.push_back({{"id", next_subscription++}, {"channelId", id}});
    }
    if (!subscriptions.empty()) {
      ws.text(true);
      ws.write(asio::buffer(
          nlohmann::json{{"op", "subscribe"}, {"subscriptions", subscriptions}}.dump()));
    }
  }
  done = true;
  watcher.join();

  const double span_s = local_messages > 1 ? (counts.last_ns - counts.first_ns) * 1e-9 : 0;
  nlohmann::json report = {
      {"url", args.url},  {"server", server},           {"channels", subscribed.size()},
      {"stop", stop},     {"messages", local_messages}, {"bytes", local_bytes},
      {"span_s", span_s}, {"messages_per_s", nullptr},  {"mb_per_s", nullptr}};
  if (span_s > 0) {
    report["messages_per_s"] = local_messages / span_s;
    report["mb_per_s"] = local_bytes / span_s / 1e6;
  }
  std::cout << report.dump() << std::endl;
  return local_messages > 0 ? 0 : 1;
}
