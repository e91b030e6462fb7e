#include "dds/bytes_reader.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

namespace vtp::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

SampleMeta ToMeta(const fdds::SampleInfo& info) {
  SampleMeta meta;
  meta.source_timestamp_ns = info.source_timestamp.to_ns();
  meta.sequence_number = info.sample_identity.sequence_number().to64long();
  const auto& guid = info.sample_identity.writer_guid();
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value),
            meta.writer_guid.begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value),
            meta.writer_guid.begin() + 12);
  return meta;
}

}  // namespace

BytesReader::BytesReader(Participant& participant, const std::string& topic_name,
                         const std::string& type_name, const QosProfile& qos,
                         BytesCallback callback, std::uint32_t max_payload_bytes)
    : participant_(participant), callback_(std::move(callback)), depth_(qos.depth) {
  topic_ = participant_.AcquireTopic(topic_name, type_name, max_payload_bytes);
  // The listener is installed at creation: transient-local history can arrive at once.
  const fdds::StatusMask mask = fdds::StatusMask::data_available()
                                << fdds::StatusMask::subscription_matched();
  reader_ =
      participant_.subscriber()->create_datareader(topic_, ToDataReaderQos(qos), &listener_, mask);
  if (reader_ == nullptr) {
    participant_.ReleaseTopic(topic_);
    throw std::runtime_error("DDS: cannot create a reader on topic '" + topic_name + "' (qos " +
                             qos.name + ")");
  }
}

BytesReader::~BytesReader() {
  {
    // Waits for a running Drain; later listener calls return at once.
    std::lock_guard<std::mutex> lock(take_mutex_);
    closed_ = true;
  }
  reader_->set_listener(nullptr);
  participant_.subscriber()->delete_datareader(reader_);
  participant_.ReleaseTopic(topic_);
}

int BytesReader::matched_writers() const {
  std::lock_guard<std::mutex> lock(match_mutex_);
  return matched_;
}

bool BytesReader::WaitForWriters(int count, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(match_mutex_);
  return match_changed_.wait_for(lock, timeout, [&] { return matched_ >= count; });
}

void BytesReader::Drain(fdds::DataReader* reader) {
  using eprosima::fastrtps::types::ReturnCode_t;
  std::lock_guard<std::mutex> lock(take_mutex_);
  if (closed_) return;
  fdds::SampleInfo info;
  // The history holds at most depth_ samples: more rejections in a row than that would
  // mean Fast DDS keeps the bad sample, so stop rather than spin on it.
  int rejected_in_a_row = 0;
  for (;;) {
    sample_.valid = true;  // only a deserialize() that rejects its payload clears it
    const bool taken = reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK;
    if (!sample_.valid) {
      // Fast DDS 2.9 drops the sample and says NO_DATA though more may follow: go on.
      undecodable_.fetch_add(1, std::memory_order_relaxed);
      if (++rejected_in_a_row > depth_) return;
      continue;
    }
    rejected_in_a_row = 0;
    if (!taken) return;
    if (!info.valid_data) continue;  // an instance state change, not a sample
    received_.fetch_add(1, std::memory_order_relaxed);
    try {
      callback_(std::span<const std::uint8_t>(sample_.bytes), ToMeta(info));
    } catch (...) {
      // Nothing may unwind into Fast DDS's listener thread.
      callback_errors_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void BytesReader::Listener::on_data_available(fdds::DataReader* reader) { owner_.Drain(reader); }

void BytesReader::Listener::on_subscription_matched(fdds::DataReader* /*reader*/,
                                                    const fdds::SubscriptionMatchedStatus& status) {
  {
    std::lock_guard<std::mutex> lock(owner_.match_mutex_);
    owner_.matched_ = status.current_count;
  }
  owner_.match_changed_.notify_all();
}

}  // namespace vtp::dds
