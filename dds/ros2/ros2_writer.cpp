#include "dds/ros2/ros2_writer.h"

#include <algorithm>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "pipeline/config_error.h"

namespace vtp::dds::ros2 {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// Type registration and topic creation must not interleave between two writers made on
// one participant from two threads.
std::mutex& CreationMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

Ros2WriterBase::Ros2WriterBase(Participant& participant, std::string_view topic,
                               const QosProfile& qos, fdds::TopicDataType* type)
    : participant_(participant) {
  std::unique_ptr<fdds::TopicDataType> owned(type);
  Require(!topic.empty(), "topic", "''", "a ROS 2 topic name is required");
  dds_topic_name_ = std::string(kRos2TopicPrefix) + std::string(topic);
  type_name_ = owned->getName();
  fdds::DomainParticipant* native = participant_.native();

  std::lock_guard<std::mutex> lock(CreationMutex());
  Require(native->lookup_topicdescription(dds_topic_name_) == nullptr, "topic", dds_topic_name_,
          "this participant already has that DDS topic (one ROS 2 publisher per topic)");
  if (native->find_type(type_name_).empty()) {
    fdds::TypeSupport support(owned.release());
    if (support.register_type(native) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("DDS: cannot register ROS 2 type '" + type_name_ + "'");
    }
  }
  topic_ = native->create_topic(dds_topic_name_, type_name_, fdds::TOPIC_QOS_DEFAULT);
  if (topic_ == nullptr) {
    throw std::runtime_error("DDS: cannot create topic '" + dds_topic_name_ + "' of type '" +
                             type_name_ + "'");
  }
  writer_ = participant_.publisher()->create_datawriter(topic_, ToDataWriterQos(qos));
  if (writer_ == nullptr) {
    native->delete_topic(topic_);
    throw std::runtime_error("DDS: cannot create a writer on topic '" + dds_topic_name_ +
                             "' (qos " + qos.name + ")");
  }
}

Ros2WriterBase::~Ros2WriterBase() {
  participant_.publisher()->delete_datawriter(writer_);
  std::lock_guard<std::mutex> lock(CreationMutex());
  participant_.native()->delete_topic(topic_);
}

bool Ros2WriterBase::WriteSample(void* sample) {
  const bool ok = writer_->write(sample);
  ++(ok ? written_ : failed_);
  return ok;
}

int Ros2WriterBase::matched_readers() const {
  fdds::PublicationMatchedStatus status;
  writer_->get_publication_matched_status(status);
  return status.current_count;
}

bool Ros2WriterBase::WaitForReaders(int count, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (matched_readers() < count) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace vtp::dds::ros2
