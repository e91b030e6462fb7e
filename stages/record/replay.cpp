#include "stages/record/replay.h"

#include <google/protobuf/descriptor.h>

#include <cmath>

#include "pipeline/config_error.h"

namespace vtp {

void ReplayParams::Check(ParamCheck& c) const {
  c.Parses([this] { io::RequireStreamTypes(streams, types); });
}

Replay::Replay(const Params& p) : p_(p) {
  for (std::size_t i = 0; i < p_.streams.size(); ++i) {
    Stream s;
    s.type = io::FindWireType(p_.types[i]);
    if (s.type == nullptr) throw ConfigError("types", "unknown wire type " + p_.types[i]);
    s.output = s.type->MakeOutput(*this, p_.streams[i]);
    streams_.push_back(std::move(s));
  }
}

void Replay::Start() {
  if (p_.path.empty()) throw ConfigError("path", "path: Replay needs the file to play");
  try {
    reader_ = record::LogReader::Open(p_.path);
  } catch (const record::LogError& e) {
    throw ConfigError("path", e.what());
  }
  const record::LogHeader& header = reader_->header();
  std::string recorded;
  for (const record::ChannelInfo& c : header.channels) {
    recorded += (recorded.empty() ? "" : ", ") + c.stream + " (" + c.type + ")";
  }
  if (recorded.empty()) recorded = "none";
  stream_of_channel_.clear();
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    const std::string& want_type = streams_[i].type->descriptor().full_name();
    const record::ChannelInfo* found = nullptr;
    for (const record::ChannelInfo& c : header.channels) {
      if (c.stream == p_.streams[i]) found = &c;
    }
    if (found == nullptr) {
      throw ConfigError("streams", p_.path + " has no stream '" + p_.streams[i] +
                                       "' (it records: " + recorded + ")");
    }
    if (found->type != want_type) {
      throw ConfigError("types", p_.path + " records '" + p_.streams[i] + "' as " + found->type +
                                     ", not " + want_type + " (" + p_.types[i] + ")");
    }
    if (found->id >= stream_of_channel_.size()) stream_of_channel_.resize(found->id + 1u, -1);
    stream_of_channel_[found->id] = static_cast<int>(i);
  }
  const auto* sim = dynamic_cast<const SimulatedClock*>(&clock());
  recorded_time_ = sim != nullptr && sim->replay();
  start_ns_ = NowNs();
  has_next_ = Advance();
  if (has_next_) first_stamp_ns_ = next_.stamp_ns;
}

bool Replay::Advance() {
  while (reader_->Next(next_)) {
    NoteDamage();
    if (next_.channel < stream_of_channel_.size() && stream_of_channel_[next_.channel] >= 0) {
      return true;
    }
    skipped_.Add();
  }
  NoteDamage();
  return false;
}

void Replay::NoteDamage() {
  const auto& damage = reader_->damage();
  for (; damage_seen_ < damage.size(); ++damage_seen_) {
    damaged_spans_.Add();
    damaged_bytes_.Add(damage[damage_seen_].bytes);
    CountBadInput();
  }
}

std::int64_t Replay::NextDeadlineNs() const {
  if (!has_next_) return deadline_ns_;
  if (recorded_time_) return next_.stamp_ns;
  if (p_.speed <= 0) return -1;
  return start_ns_ + static_cast<std::int64_t>(std::llround(
                         static_cast<double>(next_.stamp_ns - first_stamp_ns_) / p_.speed));
}

void Replay::Process() {
  if (!has_next_) {
    Finish();
    return;
  }
  deadline_ns_ = NextDeadlineNs();
  Stream& s = streams_[static_cast<std::size_t>(stream_of_channel_[next_.channel])];
  io::WireEnvelope envelope;
  if (s.type->EmitParsed(*s.output, next_.payload, envelope, UtcOffsetNs())) {
    played_.Add();
  } else {
    CountBadInput();
  }
  has_next_ = Advance();
  if (!has_next_) Finish();
}

std::vector<Stage::NamedCount> Replay::ExtraCounters() const {
  return {{"records", played_.Get()},
          {"skipped", skipped_.Get()},
          {"damaged_spans", damaged_spans_.Get()},
          {"damaged_bytes", damaged_bytes_.Get()}};
}

}  // namespace vtp
