#include "dds/initial_peers.h"

#include <arpa/inet.h>

#include <charconv>
#include <cstdint>
#include <cstdlib>

#include <fastdds/rtps/common/Locator.h>
#include <fastrtps/utils/IPLocator.h>

#include "pipeline/config_error.h"

namespace vtp::dds {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

struct Peer {
  std::string address;
  std::uint32_t port = 0;
};

// "a.b.c.d" or "a.b.c.d:port"; nullopt-like failure through `ok`.
bool SplitPeer(std::string_view item, Peer& peer) {
  const std::size_t colon = item.find(':');
  peer.address = std::string(item.substr(0, colon));
  in_addr parsed{};
  if (::inet_pton(AF_INET, peer.address.c_str(), &parsed) != 1) return false;
  peer.port = 0;
  if (colon == std::string_view::npos) return true;
  const std::string_view port = item.substr(colon + 1);
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), peer.port);
  return ec == std::errc() && end == port.data() + port.size() && peer.port >= 1 &&
         peer.port <= 65535;
}

}  // namespace

std::vector<std::string> ParseInitialPeers(std::string_view list, const std::string& origin) {
  std::vector<std::string> peers;
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    const std::string_view item = Trim(list.substr(0, comma));
    list = comma == std::string_view::npos ? std::string_view() : list.substr(comma + 1);
    if (item.empty()) continue;
    Peer peer;
    Require(SplitPeer(item, peer), origin, item,
            "not an IPv4 address with an optional :port (1..65535), e.g. 10.0.0.2 or "
            "10.0.0.2:7412");
    peers.emplace_back(item);
  }
  return peers;
}

std::vector<std::string> ResolveInitialPeers(const std::vector<std::string>& peers) {
  if (!peers.empty()) return peers;
  const char* env = std::getenv(kPeersEnvVar);
  if (env == nullptr) return {};
  return ParseInitialPeers(env, kPeersEnvVar);
}

void AddInitialPeers(const std::vector<std::string>& peers,
                     eprosima::fastdds::dds::DomainParticipantQos& qos) {
  for (const std::string& item : peers) {
    Peer peer;
    Require(SplitPeer(item, peer), "initial_peers", item, "not an IPv4 address[:port]");
    eprosima::fastrtps::rtps::Locator_t locator;
    locator.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, peer.address);
    locator.port = peer.port;  // 0: Fast DDS fills in the domain's discovery ports
    qos.wire_protocol().builtin.initialPeersList.push_back(locator);
  }
}

}  // namespace vtp::dds
