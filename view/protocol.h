#pragma once
/// @file
/// The `foxglove.websocket.v1` messages: the server's JSON messages, the binary headers,
/// and the client's JSON requests parsed and checked (no sockets here).

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "view/foxglove_server.h"

namespace vtp::view::protocol {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr unsigned char kOpMessageData = 0x01;
inline constexpr unsigned char kOpTime = 0x02;
inline constexpr std::size_t kDataHeaderBytes = 13;  ///< opcode, subscription id, log time
inline constexpr std::size_t kTimeBytes = 9;         ///< opcode, time

/// Whether a Sec-WebSocket-Protocol value (a comma-separated list) offers kSubprotocol.
bool OffersSubprotocol(std::string_view header_value);

std::string ServerInfo(const std::string& name, const std::map<std::string, std::string>& metadata,
                       const std::string& session_id);
/// `advertise` of the given channels (schemas base64-encoded unless jsonschema text).
std::string Advertise(const std::vector<std::pair<ChannelId, const ChannelSpec*>>& channels);
std::string Unadvertise(const std::vector<ChannelId>& channels);
std::string Status(int level, const std::string& message);

/// Writes opcode 0x01, the subscription id (u32 LE) and the log time (u64 LE).
void MessageDataHeader(std::uint32_t subscription, std::uint64_t log_time_ns,
                       unsigned char out[kDataHeaderBytes]);
/// Writes opcode 0x02 and the time (u64 LE).
void TimeMessage(std::uint64_t time_ns, unsigned char out[kTimeBytes]);

struct Subscription {
  std::uint32_t id = 0;
  ChannelId channel = 0;
};

/// A client's text message, checked for form (not against the server's state).
struct ClientRequest {
  enum class Op { kSubscribe, kUnsubscribe } op = Op::kSubscribe;
  std::vector<Subscription> subscriptions;      ///< subscribe
  std::vector<std::uint32_t> subscription_ids;  ///< unsubscribe
};

/// The request, or the text of the error status that answers it (malformed JSON with
/// the parser's message, a missing or unknown op, fields of the wrong type).
std::variant<ClientRequest, std::string> ParseClientText(std::string_view text);

}  // namespace vtp::view::protocol
