// FoxgloveServer against real WebSocket clients: handshake, HTTP, serverInfo and
// advertise, subscribe / unsubscribe, publish, broadcasts.
#include <gtest/gtest.h>

#include <stdexcept>

#include "tests/view/ws_test_client.h"
#include "view/base64.h"
#include "view/foxglove_server.h"
#include "view/web_files.h"

namespace vtp::view {
namespace {

using namespace std::chrono_literals;
using testing::HttpGet;
using testing::TryUpgrade;
using testing::WaitFor;
using testing::WsClient;

ServerOptions TestOptions() {
  ServerOptions options;
  options.port = 0;
  options.name = "test-server";
  options.metadata = {{"graph", "demo.yaml"}};
  options.files["/"] = {"text/html; charset=utf-8", "<html>hi</html>"};
  options.files["/app.js"] = {"text/javascript; charset=utf-8", "let x = 1;"};
  return options;
}

/// Raw schema bytes with every byte value, so base64 round-trips non-text.
std::string BinarySchema() {
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes += static_cast<char>(i);
  return bytes;
}

ChannelSpec ProtoChannel(const std::string& topic) {
  return {topic, "protobuf", "vtp.v1.ContactSet", BinarySchema(), "protobuf"};
}

/// The stats of the client whose local end is `local`, or nullopt.
std::optional<ClientStats> StatsOf(const FoxgloveServer& server, const std::string& local) {
  for (const auto& c : server.Clients()) {
    if (c.remote == local) return c;
  }
  return std::nullopt;
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<FoxgloveServer>(TestOptions());
    channel_ = server_->Advertise(ProtoChannel("/left/contacts"));
    server_->Start();
  }
  void TearDown() override { server_->Stop(); }

  /// A client that has read serverInfo and advertise.
  std::unique_ptr<WsClient> Connect() {
    auto client = std::make_unique<WsClient>(server_->port());
    EXPECT_EQ(client->ReadJson()["op"], "serverInfo");
    EXPECT_EQ(client->ReadJson()["op"], "advertise");
    return client;
  }

  std::unique_ptr<FoxgloveServer> server_;
  ChannelId channel_ = 0;
};

TEST_F(ServerTest, HandshakeNeedsTheSubprotocol) {
  const auto accepted = TryUpgrade(server_->port(), "foxglove.websocket.v1");
  EXPECT_EQ(accepted.status, 101);
  EXPECT_EQ(accepted.content_type, "foxglove.websocket.v1");  // the chosen subprotocol
  const auto among_others = TryUpgrade(server_->port(), "other, foxglove.websocket.v1");
  EXPECT_EQ(among_others.status, 101);
  const auto without = TryUpgrade(server_->port(), "");
  EXPECT_EQ(without.status, 400);
  EXPECT_NE(without.body.find("foxglove.websocket.v1"), std::string::npos) << without.body;
  EXPECT_EQ(TryUpgrade(server_->port(), "foxglove.websocket.v2").status, 400);
  WsClient client(server_->port());
  EXPECT_EQ(client.subprotocol(), "foxglove.websocket.v1");
}

TEST_F(ServerTest, ServesFilesOverHttp) {
  const auto index = HttpGet(server_->port(), "/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(index.body, "<html>hi</html>");
  const auto script = HttpGet(server_->port(), "/app.js?v=2");
  EXPECT_EQ(script.status, 200);
  EXPECT_EQ(script.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(script.body, "let x = 1;");
  EXPECT_EQ(HttpGet(server_->port(), "/missing.css").status, 404);
}

TEST(BuiltinWebFiles, HasTheIndexPage) {
  const auto files = BuiltinWebFiles();
  ASSERT_EQ(files.count("/"), 1u);
  EXPECT_EQ(files.at("/").content_type, "text/html; charset=utf-8");
  EXPECT_FALSE(files.at("/").body.empty());
}

TEST_F(ServerTest, TooManyClientsGet503) {
  server_->Stop();
  auto options = TestOptions();
  options.max_clients = 2;
  server_ = std::make_unique<FoxgloveServer>(options);
  server_->Start();
  WsClient first(server_->port());
  WsClient second(server_->port());
  ASSERT_TRUE(WaitFor([&] { return server_->Clients().size() == 2; }));
  EXPECT_EQ(TryUpgrade(server_->port(), "foxglove.websocket.v1").status, 503);
  EXPECT_EQ(HttpGet(server_->port(), "/").status, 200);  // files are still served
  EXPECT_EQ(server_->total_connections(), 2u);
}

TEST_F(ServerTest, ServerInfoThenAdvertise) {
  WsClient client(server_->port());
  const auto info = client.ReadJson();
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "test-server");
  EXPECT_EQ(info["capabilities"], nlohmann::json::array({"time"}));
  EXPECT_EQ(info["supportedEncodings"], nlohmann::json::array({"protobuf", "json"}));
  EXPECT_EQ(info["metadata"]["graph"], "demo.yaml");
  EXPECT_TRUE(info["sessionId"].is_string());
  const auto advertise = client.ReadJson();
  EXPECT_EQ(advertise["op"], "advertise");
  ASSERT_EQ(advertise["channels"].size(), 1u);
  const auto& channel = advertise["channels"][0];
  EXPECT_EQ(channel["id"], channel_);
  EXPECT_EQ(channel["topic"], "/left/contacts");
  EXPECT_EQ(channel["encoding"], "protobuf");
  EXPECT_EQ(channel["schemaName"], "vtp.v1.ContactSet");
  EXPECT_EQ(channel["schemaEncoding"], "protobuf");
  EXPECT_EQ(Base64Decode(channel["schema"].get<std::string>()), BinarySchema());
  EXPECT_EQ(server_->total_connections(), 1u);
}

TEST_F(ServerTest, JsonSchemaIsSentAsText) {
  const std::string schema = R"({"type":"object"})";
  const auto id = server_->Advertise({"/stats", "json", "vtp.Stats", schema, "jsonschema"});
  WsClient client(server_->port());
  client.ReadOp("serverInfo");
  const auto advertise = client.ReadOp("advertise");
  ASSERT_EQ(advertise["channels"].size(), 2u);
  EXPECT_EQ(advertise["channels"][1]["id"], id);
  EXPECT_EQ(advertise["channels"][1]["schema"], schema);
  EXPECT_EQ(advertise["channels"][1]["encoding"], "json");
}

TEST_F(ServerTest, SameTopicAndSchemaIsTheSameChannel) {
  EXPECT_EQ(server_->Advertise(ProtoChannel("/left/contacts")), channel_);
  EXPECT_NE(server_->Advertise(ProtoChannel("/right/contacts")), channel_);
}

TEST_F(ServerTest, SubscribedClientGetsMessagesInOrder) {
  auto client = Connect();
  EXPECT_FALSE(server_->HasSubscribers(channel_));
  EXPECT_FALSE(server_->HasFullSubscriber());
  client->Subscribe(7, channel_);
  ASSERT_TRUE(WaitFor([&] { return server_->HasSubscribers(channel_); }));
  EXPECT_TRUE(server_->HasFullSubscriber());
  for (int i = 0; i < 100; ++i) {
    server_->Publish(channel_, 1000 + i, "payload " + std::to_string(i));
  }
  for (int i = 0; i < 100; ++i) {
    const auto data = client->ReadData();
    ASSERT_TRUE(data);
    EXPECT_EQ(data->subscription, 7u);
    EXPECT_EQ(data->log_time_ns, 1000u + i);
    EXPECT_EQ(data->payload, "payload " + std::to_string(i));
  }
  ASSERT_TRUE(WaitFor([&] { return StatsOf(*server_, client->local())->messages_sent == 100; }));
  const auto stats = StatsOf(*server_, client->local());
  EXPECT_EQ(stats->dropped, 0u);
  EXPECT_EQ(stats->queued_bytes, 0u);
  EXPECT_EQ(stats->subscriptions, 1u);
}

TEST_F(ServerTest, UnsubscribeStopsMessages) {
  auto client = Connect();
  client->Subscribe(1, channel_);
  ASSERT_TRUE(WaitFor([&] { return server_->HasSubscribers(channel_); }));
  server_->Publish(channel_, 1, "before");
  EXPECT_EQ(client->ReadData()->payload, "before");
  client->SendJson({{"op", "unsubscribe"}, {"subscriptionIds", {1}}});
  ASSERT_TRUE(WaitFor([&] { return !server_->HasSubscribers(channel_); }));
  EXPECT_FALSE(server_->HasFullSubscriber());
  server_->Publish(channel_, 2, "after");
  server_->BroadcastStatus(0, "marker");  // what comes next, in order
  const auto next = client->ReadJson();
  EXPECT_EQ(next["op"], "status");
  EXPECT_EQ(next["message"], "marker");
  EXPECT_EQ(next["level"], 0);
}

TEST_F(ServerTest, FullSubscriberNeedsEveryChannel) {
  const auto second = server_->Advertise(ProtoChannel("/right/contacts"));
  auto client = Connect();
  client->Subscribe(1, channel_);
  ASSERT_TRUE(WaitFor([&] { return server_->HasSubscribers(channel_); }));
  EXPECT_FALSE(server_->HasFullSubscriber());
  client->Subscribe(2, second);
  ASSERT_TRUE(WaitFor([&] { return server_->HasFullSubscriber(); }));
  client.reset();  // gone: its subscriptions end
  ASSERT_TRUE(WaitFor([&] { return server_->Clients().empty(); }));
  EXPECT_FALSE(server_->HasSubscribers(channel_));
  EXPECT_FALSE(server_->HasFullSubscriber());
}

TEST_F(ServerTest, AdvertiseAndUnadvertiseReachConnectedClients) {
  auto client = Connect();
  const auto id = server_->Advertise(ProtoChannel("/camera/markers"));
  const auto advertise = client->ReadJson();
  EXPECT_EQ(advertise["op"], "advertise");
  ASSERT_EQ(advertise["channels"].size(), 1u);
  EXPECT_EQ(advertise["channels"][0]["id"], id);
  EXPECT_EQ(advertise["channels"][0]["topic"], "/camera/markers");
  client->Subscribe(3, id);
  ASSERT_TRUE(WaitFor([&] { return server_->HasSubscribers(id); }));
  server_->Unadvertise(id);
  const auto unadvertise = client->ReadJson();
  EXPECT_EQ(unadvertise["op"], "unadvertise");
  EXPECT_EQ(unadvertise["channelIds"], nlohmann::json::array({id}));
  EXPECT_FALSE(server_->HasSubscribers(id));
  EXPECT_EQ(StatsOf(*server_, client->local())->subscriptions, 0u);
  server_->Publish(id, 1, "ignored");  // unknown now: nothing sent
  client->Subscribe(4, id);
  const auto status = client->ReadJson();
  EXPECT_EQ(status["op"], "status");
  EXPECT_NE(status["message"].get<std::string>().find("unknown channel"), std::string::npos);
}

TEST_F(ServerTest, BroadcastTimeIsOpcode2) {
  auto client = Connect();
  server_->BroadcastTime(0x0102030405060708ull);
  const auto message = client->Read();
  ASSERT_TRUE(message);
  ASSERT_TRUE(message->binary);
  ASSERT_EQ(message->data.size(), 9u);
  EXPECT_EQ(message->data[0], 0x02);
  EXPECT_EQ(message->data.substr(1), std::string("\x08\x07\x06\x05\x04\x03\x02\x01", 8));
}

TEST_F(ServerTest, StartFailsOnAPortInUse) {
  auto options = TestOptions();
  options.port = server_->port();
  FoxgloveServer second(options);
  try {
    second.Start();
    FAIL() << "Start on a port in use";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(server_->port())),
              std::string::npos)
        << e.what();
  }
}

TEST_F(ServerTest, StopIsIdempotentAndClosesClients) {
  auto client = Connect();
  EXPECT_EQ(server_->url(), "ws://127.0.0.1:" + std::to_string(server_->port()));
  server_->Stop();
  EXPECT_FALSE(client->Read(5s));
  EXPECT_TRUE(client->ended());
  server_->Stop();
  EXPECT_TRUE(server_->Clients().empty());
}

}  // namespace
}  // namespace vtp::view
