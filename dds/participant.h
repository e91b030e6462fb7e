#pragma once
/// @file
/// A DDS DomainParticipant with an explicit transport choice, owned RAII-style.
///
/// Fast DDS's builtin transports (UDPv4 plus shared memory) are always switched off and
/// exactly the chosen ones are added:
///   shm:  SharedMemTransportDescriptor only; same-host peers only.
///   udp:  UDPv4TransportDescriptor only.
///   both: shared memory and UDPv4. A same-host sample is still delivered once, by two
///         mechanisms in Fast DDS 2.9: (1) when a peer's announcement carries
///         shared-memory locators of this host, the participant keeps only those and
///         drops the peer's UDP locators (ProxyDataFilters), so user data to that peer
///         goes over shared memory alone, while peers on other hosts get UDP; (2) were a
///         sample ever to arrive over both, the RTPS reader keeps one change per
///         (writer GUID, sequence number), so the listener still sees it once. The
///         tests check both: no user DATA reaches a same-host peer over UDP, and every
///         sample arrives exactly once.
///         Caveat: "same host" is decided from the SHM locator's host id, so two
///         containers sharing a network namespace but not /dev/shm look same-host and
///         cannot talk; give such peers `udp`.
///
/// Topics (and the OctetTopicType they use) are shared per participant and reference
/// counted, since Fast DDS allows one Topic object per name and participant.

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "dds/discovery_server.h"
#include "dds/security.h"

namespace vtp::dds {

enum class Transport { kShm, kUdp, kBoth };

/// Allowed transport names, for messages and help.
inline constexpr std::string_view kTransportNames = "shm, udp, both";
/// Largest domain id: the RTPS port mapping leaves UDP's port range above it.
inline constexpr int kMaxDomainId = 232;
/// Environment variable consulted when no domain id is given.
inline constexpr const char* kDomainEnvVar = "VTP_DDS_DOMAIN";

/// "shm" | "udp" | "both". Throws ConfigError (field "transport") naming the value and
/// the allowed names otherwise.
Transport ParseTransport(std::string_view name);
std::string_view TransportName(Transport transport);

/// `domain_id` itself when it is in 0..kMaxDomainId; for -1, the value of $VTP_DDS_DOMAIN,
/// or 0 when unset or empty. Throws ConfigError for anything else (naming the argument or
/// the variable, its value and the range).
int ResolveDomainId(int domain_id);

struct ParticipantOptions {
  int domain_id = -1;  ///< -1: from $VTP_DDS_DOMAIN (default 0)
  Transport transport = Transport::kBoth;
  std::string name = "vtpipe";  ///< participant name seen by DDS tools
  /// Unicast discovery peers "10.0.0.2[:port]" (initial_peers.h); empty: $VTP_DDS_PEERS.
  std::vector<std::string> initial_peers = {};
  /// DDS Security files (security.h); none set: an unsecured participant.
  SecurityConfig security = {};
  /// Discovery servers (discovery_server.h); none: multicast discovery.
  DiscoveryConfig discovery = {};
};

/// The participant QoS for `options`: builtin transports off, exactly the chosen
/// descriptors in user_transports. Public so tools and tests can inspect or extend it.
eprosima::fastdds::dds::DomainParticipantQos MakeParticipantQos(const ParticipantOptions& options);

/// Process-wide Fast DDS setting, on by default: endpoints of one process exchange
/// samples directly, bypassing every transport. Tests and benchmarks that must exercise
/// shared memory or UDP inside one process turn it off before creating participants.
void SetIntraprocessDelivery(bool enabled);

/// Owns a DomainParticipant with one Publisher and one Subscriber. Must outlive the
/// BytesWriter and BytesReader objects made from it. Thread-safe.
class Participant {
 public:
  /// Throws ConfigError for a bad domain id, std::runtime_error when Fast DDS refuses.
  explicit Participant(const ParticipantOptions& options = {});
  /// With a ready-made QoS (e.g. MakeParticipantQos plus a custom transport).
  Participant(int domain_id, const eprosima::fastdds::dds::DomainParticipantQos& qos);
  ~Participant();

  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const { return domain_id_; }
  eprosima::fastdds::dds::DomainParticipant* native() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }

  /// The topic `topic_name` of OctetTopicType `type_name`, registering the type and
  /// creating the topic on first use. Each call must be paired with ReleaseTopic. Throws
  /// ConfigError when the topic exists with another type name or the type is registered
  /// with another max_payload_bytes, std::runtime_error when Fast DDS refuses.
  eprosima::fastdds::dds::Topic* AcquireTopic(const std::string& topic_name,
                                              const std::string& type_name,
                                              std::uint32_t max_payload_bytes);
  void ReleaseTopic(eprosima::fastdds::dds::Topic* topic);

 private:
  struct TopicEntry {
    eprosima::fastdds::dds::Topic* topic = nullptr;
    int users = 0;
  };

  void Create(const eprosima::fastdds::dds::DomainParticipantQos& qos);

  int domain_id_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, TopicEntry> topics_;  // guarded by mutex_
};

}  // namespace vtp::dds
