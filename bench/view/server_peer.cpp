// vtpipe's FoxgloveServer serving a message file, the counterpart of
// tests/view/node/peer_server.mjs (the official FoxgloveServer) in bench/view_bench.py:
// the same messages (messages_from_vtlog.py's JSON lines), advertised the same way, sent
// in file order as fast as the client takes them once it subscribed to every channel.
//
//   server_peer --messages FILE [--port 0]
//
// Prints {"event":"listening","url":...}, then {"event":"sent",...} and exits once the
// client has taken everything. Its client queue holds the whole file (1 GiB), as the
// Node server's buffers do, so nothing is dropped: what the client receives is what was
// sent, and the rate is the server's, from its queue to the socket.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "view/base64.h"
#include "view/foxglove_server.h"

namespace {

struct Message {
  vtp::view::ChannelId channel;
  std::uint64_t log_time_ns;
  std::string payload;
};

std::size_t Queued(const vtp::view::FoxgloveServer& server) {
  std::size_t queued = 0;
  for (const auto& c : server.Clients()) queued += c.queued_bytes;
  return queued;
}

int Fail(const std::string& why) {
  std::cerr << "server_peer: " << why << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  std::uint16_t port = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--messages") {
      path = argv[i + 1];
    } else if (flag == "--port") {
      port = static_cast<std::uint16_t>(std::stoi(argv[i + 1]));
    } else {
      return Fail("unknown flag " + flag);
    }
  }
  if (path.empty()) return Fail("usage: server_peer --messages FILE [--port 0]");
  vtp::view::ServerOptions options;
  options.port = port;
  options.client_queue_bytes = std::size_t{1} << 30;
  vtp::view::FoxgloveServer server(options);
  std::ifstream in(path);
  if (!in) return Fail("cannot open " + path);
  std::map<std::string, vtp::view::ChannelId> channels;
  std::vector<Message> messages;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("channel")) {
      const auto& c = j["channel"];
      vtp::view::ChannelSpec spec;
      spec.topic = c["topic"];
      spec.encoding = c["encoding"];
      spec.schema_name = c["schemaName"];
      spec.schema_encoding = c["schemaEncoding"];
      spec.schema = vtp::view::Base64Decode(c["schema"].get<std::string>()).value_or("");
      channels[spec.topic] = server.Advertise(spec);
      continue;
    }
    auto payload = vtp::view::Base64Decode(j["payload"].get<std::string>());
    if (!payload) return Fail("bad payload in " + path);
    messages.push_back({channels.at(j["topic"]), j["log_time_ns"], std::move(*payload)});
  }
  server.Start();
  std::printf("{\"event\":\"listening\",\"url\":\"%s\"}\n", server.url().c_str());
  std::fflush(stdout);
  while (!server.HasFullSubscriber()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t bytes = 0;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    server.Publish(messages[i].channel, messages[i].log_time_ns, messages[i].payload);
    bytes += messages[i].payload.size();
  }
  while (Queued(server) > 0 && !server.Clients().empty()) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "{\"event\":\"sent\",\"messages\":%zu,\"bytes\":%llu,\"seconds\":%.6f,\"dropped\":%llu}\n",
      messages.size(), static_cast<unsigned long long>(bytes), seconds,
      static_cast<unsigned long long>(server.total_dropped()));
  std::fflush(stdout);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  server.Stop();
  return 0;
}
