// The server's parts without sockets: base64, the protocol's messages, listen addresses.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <variant>

#include "view/base64.h"
#include "view/foxglove_server.h"
#include "view/protocol.h"

namespace vtp::view {
namespace {

TEST(Base64, KnownVectorsAndRoundTrip) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
  std::string all;
  for (int i = 0; i < 256; ++i) all += static_cast<char>(i);
  for (std::size_t n = 0; n < all.size(); n += 37) {
    EXPECT_EQ(Base64Decode(Base64Encode(all.substr(0, n))), all.substr(0, n));
  }
  EXPECT_FALSE(Base64Decode("Zg="));
  EXPECT_FALSE(Base64Decode("Z!=="));
  EXPECT_FALSE(Base64Decode("Zg==Zg=="));
}

TEST(Protocol, Subprotocol) {
  EXPECT_TRUE(protocol::OffersSubprotocol("foxglove.websocket.v1"));
  EXPECT_TRUE(protocol::OffersSubprotocol("a, foxglove.websocket.v1 ,b"));
  EXPECT_FALSE(protocol::OffersSubprotocol(""));
  EXPECT_FALSE(protocol::OffersSubprotocol("foxglove.websocket.v10"));
}

TEST(Protocol, MessageDataHeaderIsLittleEndian) {
  unsigned char header[protocol::kDataHeaderBytes];
  protocol::MessageDataHeader(0x04030201u, 0x0c0b0a0908070605ull, header);
  const unsigned char expected[] = {0x01, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06,
                                    0x07, 0x08, 0x09, 0x0a, 0x0b, 0x0c};
  for (int i = 0; i < 13; ++i) EXPECT_EQ(header[i], expected[i]) << i;
}

TEST(Protocol, ParsesRequests) {
  auto parsed = protocol::ParseClientText(
      R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2},{"id":3,"channelId":4}]})");
  auto* request = std::get_if<protocol::ClientRequest>(&parsed);
  ASSERT_TRUE(request);
  ASSERT_EQ(request->subscriptions.size(), 2u);
  EXPECT_EQ(request->subscriptions[1].id, 3u);
  EXPECT_EQ(request->subscriptions[1].channel, 4u);
  parsed = protocol::ParseClientText(R"({"op":"unsubscribe","subscriptionIds":[5]})");
  request = std::get_if<protocol::ClientRequest>(&parsed);
  ASSERT_TRUE(request);
  EXPECT_EQ(request->subscription_ids, std::vector<std::uint32_t>{5});
}

TEST(Protocol, RejectsBadRequests) {
  for (const char* text :
       {"{", "3", R"({"op":3})", R"({"op":"publish"})", R"({"op":"subscribe"})",
        R"({"op":"subscribe","subscriptions":[{"id":1}]})",
        R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})",
        R"({"op":"unsubscribe","subscriptionIds":["1"]})"}) {
    const auto parsed = protocol::ParseClientText(text);
    EXPECT_TRUE(std::holds_alternative<std::string>(parsed)) << text;
  }
}

TEST(Protocol, StatusSurvivesInvalidUtf8) {
  const auto text = protocol::Status(2, "unknown op \"\xff\"");
  EXPECT_EQ(nlohmann::json::parse(text)["level"], 2);
}

TEST(ParseListenAddress, Forms) {
  std::string address;
  std::uint16_t port = 0;
  ParseListenAddress("127.0.0.1:8765", address, port);
  EXPECT_EQ(address, "127.0.0.1");
  EXPECT_EQ(port, 8765);
  ParseListenAddress("9000", address, port);
  EXPECT_EQ(address, "127.0.0.1");
  EXPECT_EQ(port, 9000);
  ParseListenAddress(":8080", address, port);
  EXPECT_EQ(address, "127.0.0.1");
  EXPECT_EQ(port, 8080);
  ParseListenAddress("0.0.0.0:0", address, port);
  EXPECT_EQ(address, "0.0.0.0");
  EXPECT_EQ(port, 0);
  ParseListenAddress("0.0.0.0:65535", address, port);
  EXPECT_EQ(port, 65535);
}

TEST(ParseListenAddress, RejectsBadText) {
  for (const char* text : {"", ":", "65536", "-1", "12ab", "host:", "1.2.3:80", "1.2.3.4:99999",
                           "1.2.3.4:80x", " 80"}) {
    std::string address = "unchanged";
    std::uint16_t port = 1;
    try {
      ParseListenAddress(text, address, port);
      ADD_FAILURE() << "accepted \"" << text << "\"";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("\"") + text + "\""), std::string::npos)
          << e.what();
      EXPECT_EQ(address, "unchanged");
      EXPECT_EQ(port, 1);
    }
  }
}

}  // namespace
}  // namespace vtp::view
