#include "dds/bytes_writer.h"

#include <algorithm>
#include <stdexcept>

#include <fastdds/dds/publisher/Publisher.hpp>

namespace vtp::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

eprosima::fastrtps::Duration_t ToDuration(std::chrono::milliseconds timeout) {
  const auto ms = std::max<std::int64_t>(timeout.count(), 0);
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ms / 1000),
                                        static_cast<std::uint32_t>(ms % 1000) * 1000000u);
}

}  // namespace

BytesWriter::BytesWriter(Participant& participant, const std::string& topic_name,
                         const std::string& type_name, const QosProfile& qos,
                         std::uint32_t max_payload_bytes)
    : participant_(participant), max_payload_bytes_(max_payload_bytes) {
  topic_ = participant_.AcquireTopic(topic_name, type_name, max_payload_bytes);
  writer_ = participant_.publisher()->create_datawriter(topic_, ToDataWriterQos(qos), &listener_,
                                                        fdds::StatusMask::publication_matched());
  if (writer_ == nullptr) {
    participant_.ReleaseTopic(topic_);
    throw std::runtime_error("DDS: cannot create a writer on topic '" + topic_name + "' (qos " +
                             qos.name + ")");
  }
}

BytesWriter::~BytesWriter() {
  writer_->set_listener(nullptr);
  participant_.publisher()->delete_datawriter(writer_);
  participant_.ReleaseTopic(topic_);
}

bool BytesWriter::Write(std::span<const std::uint8_t> bytes) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sample_.encoder = nullptr;
  // A non-null view even for no bytes, so that serialize() never falls back to `bytes`.
  static constexpr std::uint8_t kNoBytes = 0;
  sample_.view = bytes.data() != nullptr ? bytes : std::span<const std::uint8_t>(&kNoBytes, 0);
  const bool ok = WriteSample(bytes.size());
  sample_.view = {};
  return ok;
}

bool BytesWriter::Write(const OctetEncoder& encoder) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sample_.encoder = &encoder;
  const bool ok = WriteSample(encoder.size());
  sample_.encoder = nullptr;
  return ok;
}

bool BytesWriter::WriteSample(std::size_t size) {
  const bool ok = size <= max_payload_bytes_ && writer_->write(&sample_);
  (ok ? written_ : failed_).fetch_add(1, std::memory_order_relaxed);
  return ok;
}

int BytesWriter::matched_readers() const {
  std::lock_guard<std::mutex> lock(match_mutex_);
  return matched_;
}

bool BytesWriter::WaitForReaders(int count, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(match_mutex_);
  return match_changed_.wait_for(lock, timeout, [&] { return matched_ >= count; });
}

bool BytesWriter::WaitForAcknowledgments(std::chrono::milliseconds timeout) const {
  return writer_->wait_for_acknowledgments(ToDuration(timeout)) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

void BytesWriter::Listener::on_publication_matched(fdds::DataWriter* /*writer*/,
                                                   const fdds::PublicationMatchedStatus& status) {
  {
    std::lock_guard<std::mutex> lock(owner_.match_mutex_);
    owner_.matched_ = status.current_count;
  }
  owner_.match_changed_.notify_all();
}

}  // namespace vtp::dds
