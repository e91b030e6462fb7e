#include "dds/topic_discovery.h"

#include <stdexcept>
#include <tuple>
#include <utility>

#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace vtp::dds {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

TopicDiscovery::TopicDiscovery(const ParticipantOptions& options)
    : domain_id_(ResolveDomainId(options.domain_id)) {
  ParticipantOptions named = options;
  if (named.name == ParticipantOptions{}.name) named.name = "vtpipe_discovery";
  // The listener is installed at creation, so no discovery event is missed.
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(domain_id_), MakeParticipantQos(named), &listener_,
      fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw std::runtime_error("DDS: cannot create a discovery participant on domain " +
                             std::to_string(domain_id_));
  }
}

TopicDiscovery::~TopicDiscovery() {
  participant_->set_listener(nullptr);
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void TopicDiscovery::Listener::on_publisher_discovery(fdds::DomainParticipant*,
                                                      rtps::WriterDiscoveryInfo&& info) {
  const bool alive = info.status != rtps::WriterDiscoveryInfo::REMOVED_WRITER;
  owner_.Update(info.info.guid(),
                {info.info.topicName().to_string(), info.info.typeName().to_string(), true}, alive);
}

void TopicDiscovery::Listener::on_subscriber_discovery(fdds::DomainParticipant*,
                                                       rtps::ReaderDiscoveryInfo&& info) {
  const bool alive = info.status != rtps::ReaderDiscoveryInfo::REMOVED_READER;
  owner_.Update(info.info.guid(),
                {info.info.topicName().to_string(), info.info.typeName().to_string(), false},
                alive);
}

void TopicDiscovery::Update(const rtps::GUID_t& guid, Endpoint endpoint, bool alive) {
  {
    std::lock_guard lock(mutex_);
    if (alive) {
      endpoints_[guid] = std::move(endpoint);
    } else {
      endpoints_.erase(guid);
    }
  }
  changed_.notify_all();
}

std::vector<DiscoveredTopic> TopicDiscovery::Topics() const {
  std::map<std::pair<std::string, std::string>, DiscoveredTopic> by_name;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [guid, e] : endpoints_) {
      DiscoveredTopic& t = by_name[{e.topic, e.type}];
      t.topic = e.topic;
      t.type = e.type;
      (e.is_writer ? t.writers : t.readers) += 1;
    }
  }
  std::vector<DiscoveredTopic> topics;
  for (auto& [key, t] : by_name) topics.push_back(std::move(t));
  return topics;
}

std::string TopicDiscovery::WaitForWriterType(const std::string& topic,
                                              std::chrono::milliseconds timeout) const {
  std::string type;
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] {
    for (const auto& [guid, e] : endpoints_) {
      if (e.is_writer && e.topic == topic) {
        type = e.type;
        return true;
      }
    }
    return false;
  });
  return type;
}

}  // namespace vtp::dds
