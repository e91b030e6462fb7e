#include "dds/discovery_server.h"

#include <arpa/inet.h>

#include <charconv>
#include <cstdio>
#include <memory>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "pipeline/config_error.h"

namespace vtp::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

constexpr const char* kServerRule =
    "not a discovery server ADDR:PORT[#ID] (IPv4 address, port 1..65535, optional server id "
    "0..255), e.g. 10.0.0.1:11811";

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

template <class T>
bool WholeNumber(std::string_view text, T& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && ec == std::errc() && end == text.data() + text.size();
}

frtps::Locator_t UdpLocator(const DiscoveryServerAddress& server) {
  frtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  frtps::IPLocator::setIPv4(locator, server.address);
  locator.port = server.port;
  return locator;
}

frtps::GuidPrefix_t GuidPrefixOf(int id) {
  frtps::GuidPrefix_t prefix;
  const bool ok = eprosima::fastdds::rtps::get_server_client_default_guidPrefix(id, prefix);
  Require(ok, "discovery.server", id, "no conventional GUID prefix for this server id");
  return prefix;
}

}  // namespace

std::string DiscoveryServerAddress::ToString() const {
  return address + ":" + std::to_string(port) + "#" + std::to_string(id);
}

std::string DiscoveryConfig::ToString() const {
  std::string text;
  for (const DiscoveryServerAddress& s : servers) text += (text.empty() ? "" : ",") + s.ToString();
  return text;
}

DiscoveryServerAddress ParseDiscoveryServer(std::string_view text, const std::string& field,
                                            int default_id) {
  const std::string shown = "'" + std::string(text) + "'";
  DiscoveryServerAddress server;
  server.id = default_id;
  std::string_view rest = Trim(text);
  if (const std::size_t hash = rest.find('#'); hash != std::string_view::npos) {
    Require(WholeNumber(rest.substr(hash + 1), server.id) && server.id >= 0 &&
                server.id <= kMaxDiscoveryServerId,
            field, shown, kServerRule);
    rest = rest.substr(0, hash);
  }
  const std::size_t colon = rest.rfind(':');
  Require(colon != std::string_view::npos, field, shown,
          std::string(kServerRule) + " (the port is required)");
  server.address = std::string(rest.substr(0, colon));
  in_addr parsed{};
  unsigned port = 0;
  Require(::inet_pton(AF_INET, server.address.c_str(), &parsed) == 1 &&
              WholeNumber(rest.substr(colon + 1), port) && port >= 1 && port <= 65535,
          field, shown, kServerRule);
  server.port = static_cast<std::uint16_t>(port);
  Require(server.id <= kMaxDiscoveryServerId, field, shown, kServerRule);
  return server;
}

DiscoveryConfig ParseDiscoveryServers(std::string_view list, const std::string& field) {
  DiscoveryConfig config;
  int position = 0;
  while (!Trim(list).empty()) {
    const std::size_t comma = list.find(',');
    const std::string_view item = Trim(list.substr(0, comma));
    list = comma == std::string_view::npos ? std::string_view() : list.substr(comma + 1);
    Require(!item.empty(), field, "'" + std::string(item) + "'",
            "an empty item in the list of discovery servers");
    config.servers.push_back(ParseDiscoveryServer(item, field, position++));
  }
  return config;
}

std::string DiscoveryServerGuidPrefix(int id) {
  const frtps::GuidPrefix_t prefix = GuidPrefixOf(id);
  std::string text;
  char byte[4];
  for (unsigned i = 0; i < frtps::GuidPrefix_t::size; ++i) {
    std::snprintf(byte, sizeof byte, "%02x", static_cast<unsigned>(prefix.value[i]));
    text += (i == 0 ? "" : ".") + std::string(byte);
  }
  return text;
}

void ApplyDiscoveryConfig(const DiscoveryConfig& config, fdds::DomainParticipantQos& qos) {
  if (!config.uses_server()) return;
  bool has_udp = qos.transport().use_builtin_transports;
  for (const auto& descriptor : qos.transport().user_transports) {
    has_udp =
        has_udp || std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
                       descriptor) != nullptr;
  }
  Require(has_udp, "discovery.server", "'" + config.ToString() + "'",
          "a discovery server is reached over UDP; use transport udp or both, not shm");
  auto& builtin = qos.wire_protocol().builtin;
  builtin.discovery_config.discoveryProtocol = config.super_client
                                                   ? frtps::DiscoveryProtocol_t::SUPER_CLIENT
                                                   : frtps::DiscoveryProtocol_t::CLIENT;
  builtin.discovery_config.m_DiscoveryServers.clear();
  for (const DiscoveryServerAddress& server : config.servers) {
    eprosima::fastdds::rtps::RemoteServerAttributes remote;
    remote.guidPrefix = GuidPrefixOf(server.id);
    remote.metatrafficUnicastLocatorList.push_back(UdpLocator(server));
    builtin.discovery_config.m_DiscoveryServers.push_back(remote);
  }
  // Only the servers: no multicast discovery, no initial peers.
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.initialPeersList.clear();
}

fdds::DomainParticipantQos MakeDiscoveryServerQos(const DiscoveryServerAddress& listen, bool backup,
                                                  const std::string& name) {
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(name);
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  qos.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  auto& builtin = qos.wire_protocol().builtin;
  builtin.discovery_config.discoveryProtocol =
      backup ? frtps::DiscoveryProtocol_t::BACKUP : frtps::DiscoveryProtocol_t::SERVER;
  qos.wire_protocol().prefix = GuidPrefixOf(listen.id);
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(UdpLocator(listen));
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.initialPeersList.clear();
  return qos;
}

}  // namespace vtp::dds
