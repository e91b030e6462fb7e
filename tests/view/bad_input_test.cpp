// What a client sends wrong: each gets a status error (or, for an oversized frame, the
// connection closed), and the server goes on serving a healthy client.
#include <gtest/gtest.h>

#include "tests/view/ws_test_client.h"
#include "view/foxglove_server.h"

namespace vtp::view {
namespace {

using namespace std::chrono_literals;
using testing::WaitFor;
using testing::WsClient;

class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions options;
    options.port = 0;
    options.max_message_bytes = 4096;
    server_ = std::make_unique<FoxgloveServer>(options);
    channel_ = server_->Advertise({"/t", "json", "T", "{}", "jsonschema"});
    server_->Start();
  }
  void TearDown() override { server_->Stop(); }

  std::unique_ptr<WsClient> Connect() {
    auto client = std::make_unique<WsClient>(server_->port());
    EXPECT_EQ(client->ReadJson()["op"], "serverInfo");
    EXPECT_EQ(client->ReadJson()["op"], "advertise");
    return client;
  }

  /// The next message is an error status mentioning `needle`.
  static void ExpectError(WsClient& client, const std::string& needle) {
    const auto status = client.ReadJson();
    EXPECT_EQ(status["op"], "status");
    EXPECT_EQ(status["level"], 2);
    EXPECT_NE(status["message"].get<std::string>().find(needle), std::string::npos)
        << status.dump();
  }

  /// The server's count of `client`'s subscriptions (-1 when it does not know it).
  int Subscriptions(const WsClient& client) const {
    for (const auto& c : server_->Clients()) {
      if (c.remote == client.local()) return static_cast<int>(c.subscriptions);
    }
    return -1;
  }

  /// A new client subscribes and receives a message: the server is healthy.
  void ExpectServing() {
    auto healthy = Connect();
    healthy->Subscribe(1, channel_);
    ASSERT_TRUE(WaitFor([&] { return Subscriptions(*healthy) == 1; }));
    server_->Publish(channel_, 42, "{\"ok\":true}");
    const auto data = healthy->ReadData();
    ASSERT_TRUE(data);
    EXPECT_EQ(data->payload, "{\"ok\":true}");
  }

  std::unique_ptr<FoxgloveServer> server_;
  ChannelId channel_ = 0;
};

TEST_F(BadInputTest, MalformedJson) {
  auto client = Connect();
  client->SendText("{\"op\": \"subscribe\", ");
  ExpectError(*client, "malformed JSON");
  client->SendText("[1, 2]");
  ExpectError(*client, "JSON object");
  ExpectServing();
  // The bad client's connection is still open and works.
  client->Subscribe(5, channel_);
  ASSERT_TRUE(WaitFor([&] { return Subscriptions(*client) == 1; }));
  server_->Publish(channel_, 1, "{}");
  const auto data = client->ReadData();
  ASSERT_TRUE(data);
  EXPECT_EQ(data->subscription, 5u);
}

TEST_F(BadInputTest, UnknownOp) {
  auto client = Connect();
  client->SendJson({{"op", "advertiseServices"}});
  ExpectError(*client, "unknown op \"advertiseServices\"");
  client->SendJson({{"subscriptions", nlohmann::json::array()}});
  ExpectError(*client, "\"op\"");
  ExpectServing();
}

TEST_F(BadInputTest, UnknownChannelAndWrongTypes) {
  auto client = Connect();
  client->Subscribe(1, 999);
  ExpectError(*client, "unknown channel id 999");
  client->SendJson({{"op", "subscribe"}, {"subscriptions", {{{"id", "x"}, {"channelId", 1}}}}});
  ExpectError(*client, "subscribe");
  client->SendJson({{"op", "subscribe"}, {"subscriptions", 3}});
  ExpectError(*client, "\"subscriptions\" must be an array");
  client->SendJson({{"op", "unsubscribe"}, {"subscriptionIds", {-1}}});
  ExpectError(*client, "u32");
  EXPECT_FALSE(server_->HasSubscribers(channel_));
  EXPECT_EQ(server_->Clients().at(0).subscriptions, 0u);
  ExpectServing();
}

TEST_F(BadInputTest, ReusedAndUnknownSubscriptionIds) {
  auto client = Connect();
  client->Subscribe(1, channel_);
  client->Subscribe(1, channel_);
  ExpectError(*client, "subscription id 1 is already in use");
  EXPECT_EQ(server_->Clients().at(0).subscriptions, 1u);
  client->SendJson({{"op", "unsubscribe"}, {"subscriptionIds", {77}}});
  ExpectError(*client, "unknown subscription id 77");
  EXPECT_TRUE(server_->HasSubscribers(channel_));
  // Its one subscription still delivers, exactly once.
  server_->Publish(channel_, 9, "{}");
  const auto data = client->ReadData();
  ASSERT_TRUE(data);
  EXPECT_EQ(data->subscription, 1u);
  ExpectServing();
}

TEST_F(BadInputTest, BinaryFrame) {
  auto client = Connect();
  client->SendBinary(std::string("\x01\x00\x00\x00\x00", 5));
  ExpectError(*client, "binary");
  ExpectServing();
}

TEST_F(BadInputTest, OversizedFrameClosesTheConnection) {
  auto client = Connect();
  client->SendText(std::string(8192, ' '));
  EXPECT_FALSE(client->Read(10s));
  EXPECT_TRUE(client->ended());
  EXPECT_EQ(client->close_code(), 1009);
  ASSERT_TRUE(WaitFor([&] { return server_->Clients().empty(); }));
  ExpectServing();
}

TEST_F(BadInputTest, HalfAFrameThenClose) {
  auto client = Connect();
  // A masked text frame announcing 256 bytes, 10 of them sent.
  std::string frame = {'\x81', static_cast<char>(0x80 | 126), '\x01', '\x00', 'm', 'a', 's', 'k'};
  frame += "0123456789";
  client->WriteRaw(frame);
  client->DropSocket(false);
  ASSERT_TRUE(WaitFor([&] { return server_->Clients().empty(); }));
  ExpectServing();
}

TEST_F(BadInputTest, ResetConnection) {
  auto client = Connect();
  client->Subscribe(1, channel_);
  ASSERT_TRUE(WaitFor([&] { return server_->HasSubscribers(channel_); }));
  client->DropSocket(true);
  ASSERT_TRUE(WaitFor([&] { return server_->Clients().empty(); }));
  EXPECT_FALSE(server_->HasSubscribers(channel_));
  ExpectServing();
}

}  // namespace
}  // namespace vtp::view
