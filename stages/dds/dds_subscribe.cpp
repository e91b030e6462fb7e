#include "stages/dds/dds_subscribe.h"

#include <cmath>
#include <string_view>
#include <utility>

#include "dds/participant_cache.h"
#include "pipeline/config_error.h"

namespace vtp::io {

void DdsSubscribeParams::Check(ParamCheck& c) const {
  c.Parses([this] { ResolveDdsEndpoint(topic, type, qos, depth, domain_id, transport); });
  c.Parses([this] { dds::CheckSecurityFiles(security, dds::StageFieldName); });
  c.Parses([this] { dds::ParseDiscoveryServers(discovery_server, "discovery_server"); });
}

DdsSubscribe::DdsSubscribe(const Params& p)
    : p_(p),
      wire_(&WireTypeOrThrow(p.type)),
      period_ns_(std::max<std::int64_t>(1, std::llround(p.poll_period_ms * 1e6))) {
  out_ = wire_->MakeOutput(*this, "out");
}

DdsSubscribe::~DdsSubscribe() { CloseReader(); }

void DdsSubscribe::CloseReader() {
  reader_.reset();  // waits for a running callback; none runs after this
  participant_.reset();
}

void DdsSubscribe::Start() {
  DdsEndpoint endpoint =
      ResolveDdsEndpoint(p_.topic, p_.type, p_.qos, p_.depth, p_.domain_id, p_.transport);
  endpoint.participant.security = p_.security;
  endpoint.participant.discovery =
      dds::ParseDiscoveryServers(p_.discovery_server, "discovery_server");
  {
    std::lock_guard lock(mutex_);
    spare_.reserve(static_cast<std::size_t>(p_.backlog));
  }
  participant_ = dds::SharedParticipant(endpoint.participant);
  reader_ = std::make_unique<dds::BytesReader>(
      *participant_, p_.topic, wire_->dds_type_name(), endpoint.qos,
      [this](std::span<const std::uint8_t> bytes, const dds::SampleMeta&) { OnSample(bytes); });
}

void DdsSubscribe::OnSample(std::span<const std::uint8_t> bytes) {
  std::lock_guard lock(mutex_);
  std::string buffer;
  if (!spare_.empty()) {
    buffer = std::move(spare_.back());
    spare_.pop_back();
  }
  buffer.assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  pending_.push_back(std::move(buffer));
  if (pending_.size() > static_cast<std::size_t>(p_.backlog)) {
    spare_.push_back(std::move(pending_.front()));
    pending_.pop_front();
    backlog_drops_.fetch_add(1, std::memory_order_relaxed);
  }
}

void DdsSubscribe::Process() {
  if (reader_ == nullptr) return;
  // Samples whose CDR envelope Fast DDS could not decode never reached OnSample.
  const std::uint64_t undecodable = reader_->undecodable();
  for (; undecodable_seen_ < undecodable; ++undecodable_seen_) CountBadInput();
  {
    std::lock_guard lock(mutex_);
    if (pending_.empty()) return;
    std::swap(pending_, batch_);
  }
  // A sample without an origin (origin_ns 0) gets the time it entered the graph.
  const std::int64_t arrived_ns = process_start_ns() >= 0 ? process_start_ns() : NowNs();
  for (const std::string& bytes : batch_) {
    if (wire_->EmitParsed(*out_, bytes, envelope_, UtcOffsetNs(), arrived_ns)) {
      emitted_.fetch_add(1, std::memory_order_relaxed);
      if (envelope_.origin_ns == 0) no_origin_.fetch_add(1, std::memory_order_relaxed);
    } else {
      CountBadInput();
    }
  }
  std::lock_guard lock(mutex_);
  for (std::string& bytes : batch_) {
    if (spare_.size() < static_cast<std::size_t>(p_.backlog)) spare_.push_back(std::move(bytes));
  }
  batch_.clear();
}

void DdsSubscribe::Stop() { CloseReader(); }

std::vector<Stage::NamedCount> DdsSubscribe::ExtraCounters() const {
  return {{"samples", emitted()}, {"no_origin", no_origin()}, {"backlog_drops", backlog_drops()}};
}

}  // namespace vtp::io
