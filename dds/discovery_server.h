#pragma once
/// @file
/// Discovery through a Fast DDS discovery server, for networks without multicast (Wi-Fi,
/// routed subnets, some container and cloud networks; docs/multi_host.md).
///
/// A participant with servers in its DiscoveryConfig is a CLIENT of them: it announces
/// itself to the servers only, learns every other participant and endpoint from them,
/// and then exchanges samples with its peers directly (unicast). It neither sends nor
/// listens to multicast discovery and ignores initial peers. Once matched, peers keep
/// their matches while a server is down (they hold each other's leases by direct
/// liveliness messages); a participant started while no server runs finds nobody until
/// one is back.
///
/// Servers are "ADDR:PORT" (IPv4), a list separated by commas. A server's GUID prefix
/// follows Fast DDS's convention (`fast-discovery-server -i ID`, ROS_DISCOVERY_SERVER):
/// 44.53.<ID in hex>.5f.45.50.52.4f.53.49.4d.41, where ID is the server's position in
/// the list (0 for the first) unless written "ADDR:PORT#ID". `vtpipe discovery-server
/// --listen ADDR:PORT --id ID` and `fast-discovery-server -i ID -l ADDR -p PORT` are such
/// servers.
///
/// The server is reached over UDP: a client needs transport `udp` or `both`.

#include <compare>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace vtp::dds {

/// The help of DdsPublish's and DdsSubscribe's `discovery_server` parameter.
inline constexpr const char* kDiscoveryServerParamDoc =
    "discovery servers ADDR:PORT[#ID],... (the graph's discovery: section sets it); "
    "empty: multicast discovery";
/// Fast DDS's default discovery server port.
inline constexpr std::uint16_t kDefaultDiscoveryServerPort = 11811;
/// Largest server id with a conventional GUID prefix (one byte).
inline constexpr int kMaxDiscoveryServerId = 255;

struct DiscoveryServerAddress {
  std::string address;  ///< IPv4, dotted
  std::uint16_t port = kDefaultDiscoveryServerPort;
  int id = 0;  ///< selects the GUID prefix
  auto operator<=>(const DiscoveryServerAddress&) const = default;
  /// "ADDR:PORT#ID".
  std::string ToString() const;
};

struct DiscoveryConfig {
  /// Empty: the default, multicast (SIMPLE) discovery.
  std::vector<DiscoveryServerAddress> servers;
  /// SUPER_CLIENT instead of CLIENT: the servers pass it every participant's and
  /// endpoint's discovery data, not only that of topics it reads or writes (tools that
  /// list topics: `vtpipe topics`, `vtpipe echo` learning a topic's type).
  bool super_client = false;
  bool uses_server() const { return !servers.empty(); }
  auto operator<=>(const DiscoveryConfig&) const = default;
  /// "ADDR:PORT#ID,..." (ParseDiscoveryServers reads it back); "" without servers.
  std::string ToString() const;
};

/// One "ADDR:PORT" or "ADDR:PORT#ID" (`default_id` when no #ID). Throws ConfigError
/// naming `field` and the value otherwise (port 1..65535, id 0..kMaxDiscoveryServerId).
DiscoveryServerAddress ParseDiscoveryServer(std::string_view text, const std::string& field,
                                            int default_id = 0);

/// "ADDR:PORT[#ID],..." (blanks around items allowed, empty text: no server); an item
/// without #ID gets its position in the list. Throws ConfigError naming `field`.
DiscoveryConfig ParseDiscoveryServers(std::string_view list, const std::string& field);

/// The GUID prefix of server `id` ("44.53.<id>.5f.45.50.52.4f.53.49.4d.41").
std::string DiscoveryServerGuidPrefix(int id);

/// Makes `qos` a CLIENT of `config`'s servers (nothing when it has none). Throws
/// ConfigError (field "discovery.server") when `qos` has no UDPv4 transport.
void ApplyDiscoveryConfig(const DiscoveryConfig& config,
                          eprosima::fastdds::dds::DomainParticipantQos& qos);

/// The QoS of a SERVER participant with `listen`'s GUID prefix, listening for clients
/// on `listen` over UDPv4 (address 0.0.0.0: every interface). `backup`: a BACKUP server
/// instead, which keeps what it learnt in files of the working folder
/// (server-<GUID prefix>.db and .json) and reloads them when restarted after a crash.
eprosima::fastdds::dds::DomainParticipantQos MakeDiscoveryServerQos(
    const DiscoveryServerAddress& listen, bool backup = false,
    const std::string& name = "vtpipe_discovery_server");

}  // namespace vtp::dds
