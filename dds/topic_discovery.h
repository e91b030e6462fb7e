#pragma once
/// @file
/// What is on a DDS domain: a participant with no endpoints of its own that follows the
/// builtin discovery (on_publisher_discovery / on_subscriber_discovery) and keeps every
/// remote writer and reader by topic and type. `vtpipe topics` lists it; `vtpipe echo`
/// finds a topic's type with it.
///
/// ```cpp
/// vtp::dds::TopicDiscovery discovery({.transport = vtp::dds::Transport::kBoth});
/// std::this_thread::sleep_for(std::chrono::seconds(2));
/// for (const auto& t : discovery.Topics()) std::cout << t.topic << " " << t.type << "\n";
/// ```

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "dds/participant.h"

namespace vtp::dds {

struct DiscoveredTopic {
  std::string topic;
  std::string type;  ///< DDS type name, e.g. "vtp::ContactSet"
  int writers = 0;   ///< remote writers alive now
  int readers = 0;   ///< remote readers alive now
};

class TopicDiscovery {
 public:
  /// Throws ConfigError for a bad domain id, std::runtime_error when Fast DDS refuses.
  explicit TopicDiscovery(const ParticipantOptions& options = {});
  ~TopicDiscovery();

  TopicDiscovery(const TopicDiscovery&) = delete;
  TopicDiscovery& operator=(const TopicDiscovery&) = delete;

  int domain_id() const { return domain_id_; }

  /// Every (topic, type) with a live writer or reader, sorted by topic then type.
  std::vector<DiscoveredTopic> Topics() const;

  /// The DDS type name of a live writer of `topic`, waiting up to `timeout` for one to
  /// be discovered; "" when none was.
  std::string WaitForWriterType(const std::string& topic, std::chrono::milliseconds timeout) const;

 private:
  struct Endpoint {
    std::string topic;
    std::string type;
    bool is_writer = false;
  };

  class Listener final : public eprosima::fastdds::dds::DomainParticipantListener {
   public:
    explicit Listener(TopicDiscovery& owner) : owner_(owner) {}
    void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
    void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                 eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;

   private:
    TopicDiscovery& owner_;
  };

  void Update(const eprosima::fastrtps::rtps::GUID_t& guid, Endpoint endpoint, bool alive);

  int domain_id_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<eprosima::fastrtps::rtps::GUID_t, Endpoint> endpoints_;  // guarded by mutex_
  Listener listener_{*this};
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
};

}  // namespace vtp::dds
