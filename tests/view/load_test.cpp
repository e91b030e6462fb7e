// Load: a stalled client costs the publisher nothing, and many clients all get
// everything.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "tests/view/ws_test_client.h"
#include "view/foxglove_server.h"

namespace vtp::view {
namespace {

using namespace std::chrono_literals;
using testing::WaitFor;
using testing::WsClient;

#if defined(__SANITIZE_THREAD__)
constexpr std::size_t kTotalBytes = 40u << 20;  // ThreadSanitizer is ~10x slower
#else
constexpr std::size_t kTotalBytes = 200u << 20;
#endif

std::optional<ClientStats> StatsOf(const FoxgloveServer& server, const std::string& local) {
  for (const auto& c : server.Clients()) {
    if (c.remote == local) return c;
  }
  return std::nullopt;
}

std::unique_ptr<WsClient> SubscribedClient(FoxgloveServer& server, ChannelId channel,
                                           int receive_buffer = 0) {
  auto client = std::make_unique<WsClient>(server.port(), receive_buffer);
  EXPECT_EQ(client->ReadJson()["op"], "serverInfo");
  EXPECT_EQ(client->ReadJson()["op"], "advertise");
  client->Subscribe(1, channel);
  EXPECT_TRUE(WaitFor([&] {
    const auto stats = StatsOf(server, client->local());
    return stats && stats->subscriptions == 1;
  }));
  return client;
}

TEST(LoadTest, StalledClientDropsWhileAReaderGetsEverything) {
  ServerOptions options;
  options.port = 0;
  options.client_queue_bytes = 8u << 20;
  FoxgloveServer server(options);
  const auto channel = server.Advertise({"/big", "protobuf", "Big", "", "protobuf"});
  server.Start();

  auto stalled = SubscribedClient(server, channel, 4096);  // subscribes, never reads
  auto reader = SubscribedClient(server, channel);

  constexpr std::size_t kMessageBytes = 256u << 10;
  constexpr std::size_t kMessages = kTotalBytes / kMessageBytes;
  std::size_t received = 0;
  bool in_order = true;
  std::thread reading([&] {
    for (std::size_t i = 0; i < kMessages; ++i) {
      const auto data = reader->ReadData(30s);
      if (!data) return;
      in_order = in_order && data->log_time_ns == i && data->payload.size() == kMessageBytes;
      ++received;
    }
  });

  const std::string payload(kMessageBytes, 'x');
  auto longest = std::chrono::steady_clock::duration::zero();
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < kMessages; ++i) {
    // The caller's own flow control for the reader (its queue must not drop); the
    // stalled client's full queue does not hold it back.
    ASSERT_TRUE(WaitFor(
        [&] {
          return StatsOf(server, reader->local())->queued_bytes + kMessageBytes <=
                 options.client_queue_bytes;
        },
        30s));
    const auto before = std::chrono::steady_clock::now();
    server.Publish(channel, i, payload);
    longest = std::max(longest, std::chrono::steady_clock::now() - before);
  }
  const auto publishing = std::chrono::steady_clock::now() - start;
  reading.join();

  EXPECT_EQ(received, kMessages);
  EXPECT_TRUE(in_order);
  const auto reader_stats = StatsOf(server, reader->local());
  EXPECT_EQ(reader_stats->dropped, 0u);
  const auto stalled_stats = StatsOf(server, stalled->local());
  ASSERT_TRUE(stalled_stats);
  EXPECT_LE(stalled_stats->queued_bytes, options.client_queue_bytes);
  // It holds at most its queue and what the socket buffers took; the rest is dropped.
  EXPECT_GE(stalled_stats->dropped,
            kMessages - (options.client_queue_bytes + (16u << 20)) / kMessageBytes);
  EXPECT_EQ(stalled_stats->drops.size(), 1u);
  EXPECT_EQ(stalled_stats->drops.at(0).topic, "/big");
  EXPECT_EQ(stalled_stats->drops.at(0).dropped, stalled_stats->dropped);
  EXPECT_EQ(server.total_dropped(), stalled_stats->dropped);
  // Publish copies and queues: never a wait on the network.
  EXPECT_LT(longest, 200ms);
  std::cout << "published " << kMessages << " x " << kMessageBytes << " B in "
            << std::chrono::duration<double>(publishing).count() << " s, longest Publish "
            << std::chrono::duration<double, std::micro>(longest).count() << " us, stalled dropped "
            << stalled_stats->dropped << "\n";

  // Stop does not hang on the stalled client.
  const auto stop_start = std::chrono::steady_clock::now();
  server.Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - stop_start, 5s);
}

TEST(LoadTest, EightClientsGetEveryMessage) {
  ServerOptions options;
  options.port = 0;
  FoxgloveServer server(options);
  const auto channel = server.Advertise({"/t", "json", "T", "{}", "jsonschema"});
  server.Start();
  std::vector<std::unique_ptr<WsClient>> clients;
  for (int i = 0; i < 8; ++i) clients.push_back(SubscribedClient(server, channel));
  ASSERT_EQ(server.Clients().size(), 8u);
  ASSERT_TRUE(server.HasFullSubscriber());

  constexpr int kMessages = 2000;
  std::vector<int> received(clients.size(), 0);
  std::vector<std::thread> readers;
  for (std::size_t c = 0; c < clients.size(); ++c) {
    readers.emplace_back([&, c] {
      for (int i = 0; i < kMessages; ++i) {
        const auto data = clients[c]->ReadData(30s);
        if (!data || data->log_time_ns != static_cast<std::uint64_t>(i) ||
            data->payload != "{\"i\":" + std::to_string(i) + "}") {
          return;
        }
        ++received[c];
      }
    });
  }
  // Two publishing threads on two channels would reorder; one thread, many clients.
  for (int i = 0; i < kMessages; ++i)
    server.Publish(channel, i, "{\"i\":" + std::to_string(i) + "}");
  for (auto& t : readers) t.join();
  for (std::size_t c = 0; c < clients.size(); ++c) EXPECT_EQ(received[c], kMessages) << c;
  EXPECT_EQ(server.total_dropped(), 0u);
  EXPECT_EQ(server.total_connections(), 8u);
}

TEST(LoadTest, ConcurrentPublishersAndAdvertisers) {
  ServerOptions options;
  options.port = 0;
  FoxgloveServer server(options);
  const auto channel = server.Advertise({"/a", "json", "A", "{}", "jsonschema"});
  server.Start();
  auto client = SubscribedClient(server, channel);
  constexpr int kPerThread = 500;
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < kPerThread; ++i) {
        if (server.HasSubscribers(channel)) server.Publish(channel, i, "{}");
      }
    });
  }
  threads.emplace_back([&] {
    for (int i = 0; i < 50; ++i) {
      const auto id =
          server.Advertise({"/extra" + std::to_string(i), "json", "E", "{}", "jsonschema"});
      server.BroadcastTime(i);
      server.Unadvertise(id);
      (void)server.Clients();
    }
  });
  for (auto& t : threads) t.join();
  int data = 0;
  while (data < 2 * kPerThread) {
    const auto message = client->Read(30s);
    ASSERT_TRUE(message);
    if (message->binary && message->data[0] == 0x01) ++data;
  }
  EXPECT_EQ(data, 2 * kPerThread);
}

}  // namespace
}  // namespace vtp::view
