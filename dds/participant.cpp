#include "dds/participant.h"

#include <charconv>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include <fastdds/rtps/transport/TransportInterface.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "dds/initial_peers.h"
#include "dds/octet_topic_type.h"
#include "pipeline/check.h"
#include "pipeline/config_error.h"

namespace vtp::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::string DomainRule() {
  return "must be an integer DDS domain id in 0.." + std::to_string(kMaxDomainId);
}

}  // namespace

Transport ParseTransport(std::string_view name) {
  if (name == "shm") return Transport::kShm;
  if (name == "udp") return Transport::kUdp;
  if (name == "both") return Transport::kBoth;
  Require(false, "transport", "'" + std::string(name) + "'",
          "unknown DDS transport; allowed: " + std::string(kTransportNames));
  return Transport::kBoth;  // not reached
}

std::string_view TransportName(Transport transport) {
  switch (transport) {
    case Transport::kShm:
      return "shm";
    case Transport::kUdp:
      return "udp";
    case Transport::kBoth:
      return "both";
  }
  return "?";
}

int ResolveDomainId(int domain_id) {
  if (domain_id != -1) {
    Require(domain_id >= 0 && domain_id <= kMaxDomainId, "domain_id", domain_id,
            DomainRule() + " (or -1 for $" + std::string(kDomainEnvVar) + ")");
    return domain_id;
  }
  const char* env = std::getenv(kDomainEnvVar);
  if (env == nullptr || *env == '\0') return 0;
  const std::string_view text(env);
  int value = -1;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  const bool ok = error == std::errc() && end == text.data() + text.size() && value >= 0 &&
                  value <= kMaxDomainId;
  Require(ok, kDomainEnvVar, "'" + std::string(text) + "'", DomainRule());
  return value;
}

namespace {

/// Fast DDS 2.9 announces and listens for participant discovery on UDP multicast only
/// when UDP is one of the transports (it leaves out shared memory's multicast locator
/// "when another transport provides one"), so a `both` participant and a same-host `shm`
/// participant would never discover each other. A `both` participant therefore listens
/// and announces on both multicast locators of its domain, and offers both kinds of
/// unicast discovery locator.
void ListenForDiscoveryOnBoth(const ParticipantOptions& options, fdds::DomainParticipantQos& qos) {
  namespace rtps = eprosima::fastdds::rtps;
  using eprosima::fastrtps::rtps::IPLocator;
  using eprosima::fastrtps::rtps::Locator_t;
  using eprosima::fastrtps::rtps::LocatorList_t;
  const std::uint32_t port = qos.wire_protocol().port.getMulticastPort(
      static_cast<std::uint32_t>(ResolveDomainId(options.domain_id)));
  LocatorList_t multicast;
  Locator_t udp;
  udp.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(udp, 239, 255, 0, 1);  // the RTPS default discovery group
  udp.port = port;
  multicast.push_back(udp);
  // Shared memory's multicast locator as its transport makes it (no segment is opened).
  const std::unique_ptr<rtps::TransportInterface> shm(
      rtps::SharedMemTransportDescriptor().create_transport());
  VTP_CHECK(shm != nullptr);
  shm->getDefaultMetatrafficMulticastLocators(multicast, port);
  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficMulticastLocatorList = multicast;
  // Likewise for the unicast discovery locators (a shm peer drops the UDP ones): both
  // transports' defaults, port 0 for Fast DDS to fill with this participant's port.
  const std::unique_ptr<rtps::TransportInterface> udp_transport(
      rtps::UDPv4TransportDescriptor().create_transport());
  VTP_CHECK(udp_transport != nullptr);
  LocatorList_t unicast;
  udp_transport->getDefaultMetatrafficUnicastLocators(unicast, 0);
  shm->getDefaultMetatrafficUnicastLocators(unicast, 0);
  builtin.metatrafficUnicastLocatorList = unicast;
  // With no initial peers Fast DDS announces to the multicast locators above; with peers
  // it announces to the peers only, so the multicast locators join them.
  if (!builtin.initialPeersList.empty()) {
    for (const Locator_t& locator : multicast) builtin.initialPeersList.push_back(locator);
  }
}

}  // namespace

fdds::DomainParticipantQos MakeParticipantQos(const ParticipantOptions& options) {
  namespace rtps = eprosima::fastdds::rtps;
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(options.name);
  // The builtin set would add UDPv4 and shared memory whatever we choose.
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  if (options.transport != Transport::kUdp) {
    qos.transport().user_transports.push_back(
        std::make_shared<rtps::SharedMemTransportDescriptor>());
  }
  if (options.transport != Transport::kShm) {
    qos.transport().user_transports.push_back(std::make_shared<rtps::UDPv4TransportDescriptor>());
    AddInitialPeers(ResolveInitialPeers(options.initial_peers), qos);
  }
  if (options.transport == Transport::kBoth) ListenForDiscoveryOnBoth(options, qos);
  AddSecurityProperties(options.security, qos);
  ApplyDiscoveryConfig(options.discovery, qos);
  return qos;
}

void SetIntraprocessDelivery(bool enabled) {
  // Load the XML profiles first, so that a later implicit load cannot override this.
  fdds::DomainParticipantFactory::get_instance()->load_profiles();
  eprosima::fastrtps::LibrarySettingsAttributes settings =
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
  settings.intraprocess_delivery =
      enabled ? eprosima::fastrtps::INTRAPROCESS_FULL : eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
}

Participant::Participant(const ParticipantOptions& options)
    : domain_id_(ResolveDomainId(options.domain_id)) {
  Create(MakeParticipantQos(options));
}

Participant::Participant(int domain_id, const fdds::DomainParticipantQos& qos)
    : domain_id_(ResolveDomainId(domain_id)) {
  Create(qos);
}

void Participant::Create(const fdds::DomainParticipantQos& qos) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id_), qos);
  if (participant_ == nullptr) {
    throw std::runtime_error("DDS: cannot create a participant on domain " +
                             std::to_string(domain_id_));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("DDS: cannot create a publisher and subscriber on domain " +
                             std::to_string(domain_id_));
  }
}

Participant::~Participant() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Every BytesWriter/BytesReader must be gone: they hold endpoints of this participant.
    VTP_CHECK(topics_.empty());
  }
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::AcquireTopic(const std::string& topic_name, const std::string& type_name,
                                       std::uint32_t max_payload_bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto found = topics_.find(topic_name);
  if (found != topics_.end()) {
    Require(found->second.topic->get_type_name() == type_name, "topic", topic_name,
            "already used with DDS type '" + found->second.topic->get_type_name() + "', not '" +
                type_name + "'");
    ++found->second.users;
    return found->second.topic;
  }

  fdds::TypeSupport registered = participant_->find_type(type_name);
  if (registered.empty()) {
    fdds::TypeSupport type(new OctetTopicType(type_name, max_payload_bytes));
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("DDS: cannot register type '" + type_name + "'");
    }
  } else {
    const auto* octet_type = dynamic_cast<const OctetTopicType*>(registered.get());
    Require(octet_type != nullptr && octet_type->max_payload_bytes() == max_payload_bytes,
            "max_payload_bytes", max_payload_bytes,
            "DDS type '" + type_name + "' is already registered on this participant " +
                (octet_type
                     ? "with max_payload_bytes " + std::to_string(octet_type->max_payload_bytes())
                     : std::string("as another kind of type")));
  }

  fdds::Topic* topic = participant_->create_topic(topic_name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw std::runtime_error("DDS: cannot create topic '" + topic_name + "' of type '" + type_name +
                             "'");
  }
  topics_[topic_name] = TopicEntry{topic, 1};
  return topic;
}

void Participant::ReleaseTopic(fdds::Topic* topic) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto found = topics_.find(topic->get_name());
  VTP_CHECK(found != topics_.end() && found->second.topic == topic);
  if (--found->second.users > 0) return;
  participant_->delete_topic(topic);
  topics_.erase(found);
}

}  // namespace vtp::dds
