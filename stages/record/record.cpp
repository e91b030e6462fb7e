#include "stages/record/record.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "pipeline/config_error.h"
#include "record/schema_set.h"

namespace vtp {

namespace {

constexpr std::size_t kFrameHeaderBytes = 14;  // channel u16, stamp_ns i64, bytes u32

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

record::FsyncPolicy FsyncOf(const std::string& s) {
  if (s == "never") return record::FsyncPolicy::kNever;
  if (s == "flush") return record::FsyncPolicy::kEveryFlush;
  return record::FsyncPolicy::kOnClose;
}

}  // namespace

void RecordParams::Check(ParamCheck& c) const {
  c.Parses([this] { io::RequireStreamTypes(streams, types); });
  c.Require(streams.size() <= 0xFFFF, "streams", streams.size(), "at most 65535 streams");
}

Record::Record(const Params& p) : p_(p) {
  for (std::size_t i = 0; i < p_.streams.size(); ++i) {
    Stream s;
    s.type = io::FindWireType(p_.types[i]);
    if (s.type == nullptr) throw ConfigError("types", "unknown wire type " + p_.types[i]);
    s.input = s.type->MakeInput(*this, p_.streams[i]);
    streams_.push_back(std::move(s));
  }
}

Record::~Record() {
  if (thread_.joinable()) {
    ring_->Close();
    thread_.join();
  }
}

void Record::Start() {
  if (p_.path.empty()) throw ConfigError("path", "path: Record needs the file to write");
  std::vector<record::ChannelInfo> channels;
  std::vector<const google::protobuf::Descriptor*> descriptors;
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    const google::protobuf::Descriptor& d = streams_[i].type->descriptor();
    channels.push_back({static_cast<std::uint16_t>(i), p_.streams[i], d.full_name()});
    descriptors.push_back(&d);
  }
  // A folder that cannot be created or a file that cannot be opened is a bad path,
  // whatever on_write_error says; a header the disk refuses is a write error.
  try {
    writer_ = std::make_unique<record::LogWriter>(
        p_.path, record::BuildDescriptorSet(descriptors), channels,
        record::LogWriterOptions{1 << 20, FsyncOf(p_.fsync)});
  } catch (const record::LogError& e) {
    const std::string what = e.what();
    if (what.find("cannot create") != std::string::npos || stop_graph()) {
      std::string streams;
      for (const std::string& s : p_.streams) streams += (streams.empty() ? "" : ", ") + s;
      throw ConfigError("path", "recording " + streams + " to " + p_.path + ": " + what);
    }
    FailWriting("recording to " + p_.path + " failed: the header cannot be written: " + what);
    return;
  }
  ring_ = std::make_unique<record::ByteRing>(static_cast<std::size_t>(p_.ring_bytes));
  bytes_scratch_.reserve(64 << 10);
  thread_ = std::thread([this] { WriterLoop(); });
}

void Record::FailWriting(const std::string& message) {
  writer_error_ = message;
  writer_failed_.store(true, std::memory_order_release);
  if (!stop_graph()) {
    std::fprintf(stderr,
                 "Record %s: %s; recording stopped, the graph goes on (on_write_error: "
                 "stop_recording)\n",
                 name().c_str(), message.c_str());
  }
}

std::string Record::write_error() const {
  return writer_failed_.load(std::memory_order_acquire) ? writer_error_ : std::string();
}

void Record::ThrowIfWriterFailed() {
  if (stop_graph() && writer_failed_.load(std::memory_order_acquire)) {
    throw std::runtime_error(writer_error_);
  }
}

void Record::DiscardInputs() {
  for (Stream& s : streams_) {
    while (s.type->Discard(*s.input)) lost_.Add();
  }
}

void Record::Process() {
  ThrowIfWriterFailed();
  if (writer_failed_.load(std::memory_order_acquire)) {
    DiscardInputs();
    return;
  }
  // One message from each input that has one, so no stream starves another.
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    Stream& s = streams_[i];
    if (!s.input->HasData()) continue;
    io::WireEnvelope envelope;
    if (!s.type->ReadSerialized(*s.input, p_.streams[i], p_.frame_id, bytes_scratch_, envelope,
                                UtcOffsetNs())) {
      continue;
    }
    Enqueue(static_cast<std::uint16_t>(i), envelope);
  }
}

void Record::Enqueue(std::uint16_t channel, const io::WireEnvelope& envelope) {
  unsigned char head[kFrameHeaderBytes];
  record::internal::PutLe(head, channel);
  record::internal::PutLe(head + 2, envelope.stamp_ns);
  record::internal::PutLe(head + 10, static_cast<std::uint32_t>(bytes_scratch_.size()));
  const std::size_t need = sizeof head + bytes_scratch_.size();
  if (need > ring_->capacity() || bytes_scratch_.size() > record::kMaxPayloadBytes) {
    dropped_.Add();
    return;
  }
  if (ring_->TryWrite(head, sizeof head, bytes_scratch_.data(), bytes_scratch_.size())) return;
  if (p_.policy == "drop") {
    dropped_.Add();
    return;
  }
  // block: wait for the writer thread; this is the disk being too slow, so count it.
  stalls_.Add();
  const std::int64_t t0 = SteadyNs();
  while (!ring_->TryWrite(head, sizeof head, bytes_scratch_.data(), bytes_scratch_.size())) {
    if (writer_failed_.load(std::memory_order_acquire)) {
      lost_.Add();
      break;
    }
    ring_->WaitForRoom(need, 1'000'000);
  }
  stall_ns_.Add(static_cast<std::uint64_t>(SteadyNs() - t0));
  ThrowIfWriterFailed();
}

void Record::WriterLoop() {
  std::string payload;
  payload.reserve(64 << 10);
  unsigned char head[kFrameHeaderBytes];
  std::uint16_t channel = 0;
  bool any = false;
  try {
    for (;;) {
      if (ring_->Readable() == 0) {
        if (ring_->closed() && ring_->Readable() == 0) break;
        writer_->Flush();
        while (ring_->Readable() == 0 && !ring_->closed()) ring_->WaitForData(1'000'000);
        continue;
      }
      ring_->Peek(0, head, sizeof head);
      channel = record::internal::GetLe<std::uint16_t>(head);
      any = true;
      const auto stamp_ns = record::internal::GetLe<std::int64_t>(head + 2);
      const auto n = record::internal::GetLe<std::uint32_t>(head + 10);
      payload.resize(n);
      ring_->Peek(sizeof head, payload.data(), n);
      ring_->Consume(sizeof head + n);
      writer_->Write(channel, stamp_ns, payload);
      written_.Add();
      bytes_.RaiseTo(writer_->bytes_written());
    }
    writer_->Close();
    bytes_.RaiseTo(writer_->bytes_written());
  } catch (const std::exception& e) {
    const std::string stream = any ? p_.streams[channel] : std::string("(none yet)");
    FailWriting("recording to " + p_.path + " failed: record " +
                std::to_string(written_.Get() + 1) + " (stream " + stream +
                ") cannot be written, the file keeps its first " +
                std::to_string(writer_->bytes_in_file()) + " bytes: " + e.what());
    try {
      writer_->Close();  // a failed writer only closes the file
    } catch (const std::exception&) {
    }
    DiscardAfterFailure();
  }
}

void Record::DiscardAfterFailure() {
  // Keep draining so a blocked graph thread is released; those records are lost.
  unsigned char head[kFrameHeaderBytes];
  while (!ring_->closed() || ring_->Readable() > 0) {
    if (ring_->Readable() == 0) {
      ring_->WaitForData(1'000'000);
      continue;
    }
    ring_->Peek(0, head, sizeof head);
    ring_->Consume(sizeof head + record::internal::GetLe<std::uint32_t>(head + 10));
    lost_in_writer_.Add();
  }
}

void Record::Stop() {
  if (!thread_.joinable()) return;
  ring_->Close();
  thread_.join();
  ThrowIfWriterFailed();
}

std::vector<Stage::NamedCount> Record::ExtraCounters() const {
  return {{"records", written_.Get()},
          {"bytes", bytes_.Get()},
          {"dropped", dropped_.Get()},
          {"stalls", stalls_.Get()},
          {"stall_ns", stall_ns_.Get()},
          {"write_errors", write_errors()},
          {"lost", lost()}};
}

}  // namespace vtp
