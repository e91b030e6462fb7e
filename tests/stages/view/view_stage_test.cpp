/// @file
/// The View stage in a running graph, with real WebSocket clients (tests/view's Beast
/// client): a client that reads sees every message of the run, in order; a client that
/// subscribes to everything and never reads costs the graph nothing (no drops on its
/// edges, no stall, every frame processed) while its own drops grow and its queue stays
/// within its bound.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <future>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/view/view.h"
#include "tests/view/ws_test_client.h"
#include "vtp/tactile.pb.h"

namespace vtp {
namespace {

using view::testing::WsClient;
using namespace std::chrono_literals;

constexpr std::int64_t kFrames = 600;

std::string GraphText(std::int64_t client_queue_bytes) {
  return R"yaml(name: view_test
clock: simulated
stages:
  left_array:
    kind: TactileSim
    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1000, seed: 3}
  left_calib: {kind: TaxelCalibration, params: {gain_pa_per_count: 10, tare_frames: 5}}
  left_contacts: {kind: ContactFeatures, params: {threshold_pa: 150}}
  left_slip: {kind: ShearSlip}
  left_sink: {kind: ContactSink}
connections:
  - {from: left_array.frames, to: left_calib.raw, overflow: block}
  - {from: left_calib.frames, to: left_contacts.frames}
  - {from: left_contacts.contacts, to: left_slip.features}
  - {from: left_slip.contacts, to: left_sink.contacts}
  - {from: left_slip.events, to: left_sink.events}
view: {listen: "127.0.0.1:0", wait_for_client_s: 30, drain_s: 10, client_queue_bytes: )yaml" +
         std::to_string(client_queue_bytes) + "}\n";
}

/// A client that takes serverInfo and the advertisement and subscribes to every channel
/// (subscription id = channel id); the topics by channel id.
std::map<std::uint32_t, std::string> SubscribeToEverything(WsClient& client) {
  EXPECT_EQ(client.ReadOp("serverInfo")["name"], "vtpipe");
  const nlohmann::json advertise = client.ReadOp("advertise");
  std::map<std::uint32_t, std::string> topics;
  for (const auto& channel : advertise["channels"]) {
    const auto id = channel["id"].get<std::uint32_t>();
    topics[id] = channel["topic"].get<std::string>();
    client.Subscribe(id, id);
  }
  return topics;
}

struct ViewRun {
  std::unique_ptr<Graph> graph;
  View* view = nullptr;
  std::promise<std::uint16_t> port;
};

void StartGraph(ViewRun& run, Executor& executor) {
  run.view = dynamic_cast<View*>(run.graph->FindStage("view"));
  ASSERT_NE(run.view, nullptr);
  run.view->SetOnListening([&run](const std::string& url) {
    run.port.set_value(static_cast<std::uint16_t>(std::stoi(url.substr(url.rfind(':') + 1))));
  });
  executor.Start();  // waits in View::Start until a client subscribes to every channel
}

TEST(ViewStage, AReadingClientSeesEveryMessageOfTheRunInOrder) {
  ViewRun run;
  run.graph = Graph::FromText(GraphText(64 << 20), "view_test.yaml", BuiltinCatalog());
  std::future<std::uint16_t> port = run.port.get_future();
  std::map<std::string, std::vector<std::string>> payloads;  // by topic
  std::thread reader([&] {
    WsClient client(port.get());
    const auto topics = SubscribeToEverything(client);
    while (auto m = client.Read(30s)) {
      if (!m->binary || m->data[0] != 0x01) continue;  // time messages
      const auto data = view::testing::ParseData(*m);
      if (data) payloads[topics.at(data->subscription)].push_back(data->payload);
    }
    EXPECT_TRUE(client.ended());  // the server closed at the end of the run
  });
  Executor executor(*run.graph, RunOptions{0, kFrames});
  StartGraph(run, executor);
  executor.Join();
  reader.join();
  ASSERT_FALSE(executor.failure().has_value());

  // Every contact set ShearSlip emitted, numbered without a gap, from the right port.
  const auto& contacts = payloads["/left_slip/contacts"];
  const Stage* slip = run.graph->FindStage("left_slip");
  ASSERT_EQ(contacts.size(), slip->metrics().processed.Get());
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    v1::ContactSet set;
    ASSERT_TRUE(set.ParseFromString(contacts[i]));
    EXPECT_EQ(set.header().seq(), i);
    EXPECT_EQ(set.header().source(), "left_slip.contacts");
  }
  EXPECT_EQ(payloads["/left_array/frames"].size(), static_cast<std::size_t>(kFrames));
  // Image channels are limited to 30 Hz of graph time: 0.6 s of frames gives about 18.
  const std::size_t images = payloads["/left_calib/frames/image"].size();
  EXPECT_GE(images, 17u);
  EXPECT_LE(images, 19u);
  EXPECT_EQ(run.view->ExtraCounters()[2].value, 0u);  // client_drops
}

TEST(ViewStage, AClientThatNeverReadsCostsTheGraphNothing) {
  constexpr std::int64_t kQueueBytes = 64 << 10;
  ViewRun run;
  run.graph = Graph::FromText(GraphText(kQueueBytes), "view_test.yaml", BuiltinCatalog());
  std::future<std::uint16_t> port = run.port.get_future();
  std::atomic<bool> done{false};
  std::size_t most_queued = 0;
  std::thread stalled([&] {
    WsClient client(port.get(), 4096);  // a small receive buffer: the socket fills fast
    SubscribeToEverything(client);
    // Never reads again; watches its own queue on the server meanwhile.
    while (!done.load()) {
      if (const view::FoxgloveServer* server = run.view->server()) {
        for (const view::ClientStats& c : server->Clients()) {
          most_queued = std::max(most_queued, c.queued_bytes);
        }
      }
      std::this_thread::sleep_for(1ms);
    }
  });
  Executor executor(*run.graph, RunOptions{0, kFrames});
  StartGraph(run, executor);
  ASSERT_TRUE(executor.WaitFor(120'000'000'000));  // finishes: nothing waited for the client
  done = true;
  executor.Join();
  stalled.join();
  ASSERT_FALSE(executor.failure().has_value());
  for (const auto& edge : run.graph->edges()) {
    EXPECT_EQ(edge->metrics().dropped_oldest.Get(), 0u) << edge->name();
    EXPECT_EQ(edge->metrics().dropped_newest.Get(), 0u) << edge->name();
  }
  // Every frame went through: all read by the calibration, all but its 5 tare frames
  // on to the slip stage.
  EXPECT_EQ(run.graph->FindStage("left_calib")->metrics().processed.Get(),
            static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(run.graph->FindStage("left_slip")->metrics().processed.Get(),
            static_cast<std::uint64_t>(kFrames - 5));
  const std::uint64_t client_drops = run.view->ExtraCounters()[2].value;
  EXPECT_GT(client_drops, 0u);
  // The queue held at most its bound (a message is taken only when it fits).
  EXPECT_LE(most_queued, static_cast<std::size_t>(kQueueBytes));
}

}  // namespace
}  // namespace vtp
