#include "view/protocol.h"

#include <limits>
#include <nlohmann/json.hpp>

#include "view/base64.h"

namespace vtp::view::protocol {
namespace {

using nlohmann::json;

void PutLittleEndian(std::uint64_t value, std::size_t bytes, unsigned char* out) {
  for (std::size_t i = 0; i < bytes; ++i) out[i] = static_cast<unsigned char>(value >> (8 * i));
}

/// A u32 field: the value, or false when missing or not an unsigned integer that fits.
bool GetU32(const json& object, const char* key, std::uint32_t& out) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_integer()) return false;
  if (it->is_number_unsigned()) {
    const auto v = it->get<std::uint64_t>();
    if (v > std::numeric_limits<std::uint32_t>::max()) return false;
    out = static_cast<std::uint32_t>(v);
    return true;
  }
  const auto v = it->get<std::int64_t>();
  if (v < 0 || v > std::numeric_limits<std::uint32_t>::max()) return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}

std::variant<ClientRequest, std::string> ParseSubscribe(const json& message) {
  const auto it = message.find("subscriptions");
  if (it == message.end() || !it->is_array()) {
    return std::string("subscribe: \"subscriptions\" must be an array of {id, channelId}");
  }
  ClientRequest request;
  request.op = ClientRequest::Op::kSubscribe;
  for (const json& entry : *it) {
    Subscription s;
    if (!entry.is_object() || !GetU32(entry, "id", s.id) ||
        !GetU32(entry, "channelId", s.channel)) {
      return "subscribe: each subscription must be {\"id\": u32, \"channelId\": u32}, not " +
             entry.dump();
    }
    request.subscriptions.push_back(s);
  }
  return request;
}

std::variant<ClientRequest, std::string> ParseUnsubscribe(const json& message) {
  const auto it = message.find("subscriptionIds");
  if (it == message.end() || !it->is_array()) {
    return std::string("unsubscribe: \"subscriptionIds\" must be an array of u32");
  }
  ClientRequest request;
  request.op = ClientRequest::Op::kUnsubscribe;
  for (const json& entry : *it) {
    const json wrapper = {{"id", entry}};
    std::uint32_t id = 0;
    if (!GetU32(wrapper, "id", id)) {
      return "unsubscribe: subscription ids must be u32, not " + entry.dump();
    }
    request.subscription_ids.push_back(id);
  }
  return request;
}

}  // namespace

bool OffersSubprotocol(std::string_view header_value) {
  while (!header_value.empty()) {
    const auto comma = header_value.find(',');
    std::string_view token = header_value.substr(0, comma);
    while (!token.empty() && (token.front() == ' ' || token.front() == '\t'))
      token.remove_prefix(1);
    while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.remove_suffix(1);
    if (token == kSubprotocol) return true;
    if (comma == std::string_view::npos) break;
    header_value.remove_prefix(comma + 1);
  }
  return false;
}

std::string ServerInfo(const std::string& name, const std::map<std::string, std::string>& metadata,
                       const std::string& session_id) {
  json message = {{"op", "serverInfo"},
                  {"name", name},
                  {"capabilities", json::array({"time"})},
                  {"supportedEncodings", json::array({"protobuf", "json"})},
                  {"metadata", json::object()},
                  {"sessionId", session_id}};
  for (const auto& [key, value] : metadata) message["metadata"][key] = value;
  return message.dump();
}

std::string Advertise(const std::vector<std::pair<ChannelId, const ChannelSpec*>>& channels) {
  json list = json::array();
  for (const auto& [id, spec] : channels) {
    const bool text_schema = spec->schema_encoding == "jsonschema";
    list.push_back({{"id", id},
                    {"topic", spec->topic},
                    {"encoding", spec->encoding},
                    {"schemaName", spec->schema_name},
                    {"schema", text_schema ? spec->schema : Base64Encode(spec->schema)},
                    {"schemaEncoding", spec->schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string Unadvertise(const std::vector<ChannelId>& channels) {
  return json{{"op", "unadvertise"}, {"channelIds", channels}}.dump();
}

std::string Status(int level, const std::string& message) {
  // Invalid UTF-8 (from a client's text) is replaced rather than thrown on.
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

void MessageDataHeader(std::uint32_t subscription, std::uint64_t log_time_ns,
                       unsigned char out[kDataHeaderBytes]) {
  out[0] = kOpMessageData;
  PutLittleEndian(subscription, 4, out + 1);
  PutLittleEndian(log_time_ns, 8, out + 5);
}

void TimeMessage(std::uint64_t time_ns, unsigned char out[kTimeBytes]) {
  out[0] = kOpTime;
  PutLittleEndian(time_ns, 8, out + 1);
}

std::variant<ClientRequest, std::string> ParseClientText(std::string_view text) {
  json message;
  try {
    message = json::parse(text);
  } catch (const json::parse_error& e) {
    return std::string("malformed JSON: ") + e.what();
  }
  if (!message.is_object()) return std::string("a message must be a JSON object with an \"op\"");
  const auto op = message.find("op");
  if (op == message.end() || !op->is_string()) {
    return std::string("a message must have a string \"op\"");
  }
  const auto& name = op->get_ref<const std::string&>();
  if (name == "subscribe") return ParseSubscribe(message);
  if (name == "unsubscribe") return ParseUnsubscribe(message);
  return "unknown op \"" + name + "\" (this server takes subscribe and unsubscribe)";
}

}  // namespace vtp::view::protocol
