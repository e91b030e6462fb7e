#pragma once
/// @file
/// Unicast initial peers for DDS discovery, for networks where multicast does not reach
/// the other host (different subnets, routers, Wi-Fi, some cloud and container networks).
///
/// A list of IPv4 addresses, each optionally with a port: "10.0.0.2,10.0.0.3:7412". An
/// address without a port means the well-known discovery ports of participant ids
/// 0..3 of the domain (Fast DDS's maxInitialPeersRange), so up to four vtpipe processes
/// per peer host are found. Peers are added to multicast discovery, not instead of it.
/// Set per participant (ParticipantOptions::initial_peers) or for every participant of
/// a process with $VTP_DDS_PEERS (used when the option is empty). They apply to the UDP
/// transport (`udp`, `both`).

#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace vtp::dds {

inline constexpr const char* kPeersEnvVar = "VTP_DDS_PEERS";

/// Splits "a,b:port" (spaces allowed around items, empty items ignored) and checks each
/// item. Throws ConfigError (field `origin`) naming the bad item.
std::vector<std::string> ParseInitialPeers(std::string_view list, const std::string& origin);

/// `peers` when not empty, else the parsed $VTP_DDS_PEERS (empty when unset).
std::vector<std::string> ResolveInitialPeers(const std::vector<std::string>& peers);

/// Adds `peers` (as ParseInitialPeers checks them) to qos's initial peer list as UDPv4
/// locators.
void AddInitialPeers(const std::vector<std::string>& peers,
                     eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace vtp::dds
