#include "stages/serial/serial_tactile.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "pipeline/config_error.h"
#include "stages/serial/decoder_factory.h"
#include "stages/serial/synced_device_clock.h"

namespace vtp {
namespace {

constexpr int kReadTimeoutMs = 20;      // bounds how long Stop waits for the reader
constexpr int kCommandTimeoutMs = 100;  // start/stop commands to a device that may hang
constexpr std::size_t kReadBufferBytes = 16384;

}  // namespace

SerialTactile::SerialTactile(const Params& p)
    : params_(p),
      poll_period_ns_(static_cast<std::int64_t>(std::llround(p.poll_period_s * 1e9))),
      device_clock_(std::make_unique<serial::ReceiveTimeClock>()),
      read_buffer_(kReadBufferBytes) {
  ValidateParams(p);
  std::string error;
  decoder_ = serial::MakeFrameDecoder(p, error);
  if (!decoder_) throw ConfigError("protocol", error);
  static_assert(serial::kMaxDecodedTaxels == kMaxTaxels);
  scratch_.pitch_m = p.pitch_m;
  scratch_.unit = TactileUnit::kRawCounts;
  scratch_.layout = p.layout == "cylinder" ? TactileLayout::kCylinder : TactileLayout::kFlat;
  scratch_.radius_m = p.radius_m;
  if (p.clock_sync) {
    // The device time fields that wrap: DSACON32m's u32 ms, a framed u32 timestamp.
    const bool u32_time =
        p.protocol == "dsacon32m" || (p.protocol == "framed" && p.framed_timestamp == "u32");
    device_clock_ = std::make_unique<serial::SyncedDeviceClock>(u32_time ? 1ull << 32 : 0);
  }
}

SerialTactile::~SerialTactile() { Stop(); }

void SerialTactile::set_device_clock(std::unique_ptr<serial::DeviceClock> clock) {
  VTP_CHECK(!reader_.joinable());
  device_clock_ = std::move(clock);
}

void SerialTactile::Start() {
  if (reader_.joinable()) return;
  queue_ =
      std::make_unique<SpscRing<QueuedFrame>>(static_cast<std::size_t>(params_.queue_capacity));
  stopping_.store(false, std::memory_order_release);
  reader_ = std::thread([this] { ReaderLoop(); });
}

void SerialTactile::Stop() {
  {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    stopping_.store(true, std::memory_order_release);
  }
  stop_cv_.notify_all();
  if (reader_.joinable()) reader_.join();
}

void SerialTactile::Process() {
  if (!queue_) return;
  while (QueuedFrame* queued = queue_->Front()) {
    for (EdgeBase* edge : frames.edges()) {
      if (!edge->HasRoom()) return;  // a blocking edge is full: the rest waits here
    }
    frames.Emit(queued->frame, queued->origin_ns);
    queue_->PopFront();
    emitted_.Add();
  }
}

std::vector<Stage::NamedCount> SerialTactile::ExtraCounters() const {
  return {{"frames", emitted_.Get()},
          {"decoded_frames", decoded_.Get()},
          {"garbage_bytes", garbage_bytes_.Get()},
          {"bad_checksum", bad_checksum_.Get()},
          {"bad_length", bad_length_.Get()},
          {"bad_value", bad_value_.Get()},
          {"other_packets", other_packets_.Get()},
          {"lost_frames", lost_frames_.Get()},
          {"queue_drops", queue_drops_.Get()},
          {"reconnects", reconnects_.Get()}};
}

std::string SerialTactile::last_error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return last_error_;
}

void SerialTactile::SetError(const std::string& error) {
  std::lock_guard<std::mutex> lock(error_mutex_);
  last_error_ = error;
}

bool SerialTactile::WaitUnlessStopping(double seconds) {
  std::unique_lock<std::mutex> lock(stop_mutex_);
  return !stop_cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                            [this] { return stopping_.load(std::memory_order_acquire); });
}

void SerialTactile::ReaderLoop() {
  double backoff_s = params_.reopen_initial_s;
  bool ever_opened = false;
  bool failure_reported = false;
  while (!stopping_.load(std::memory_order_acquire)) {
    if (!port_.is_open()) {
      if (TryOpen(ever_opened)) {
        ever_opened = true;
        failure_reported = false;
      } else {
        if (!failure_reported) {
          std::fprintf(stderr, "SerialTactile %s: %s; retrying up to every %g s\n", name().c_str(),
                       last_error().c_str(), params_.reopen_max_s);
          failure_reported = true;
        }
        if (!WaitUnlessStopping(backoff_s)) break;
        backoff_s = std::min(backoff_s * 2, params_.reopen_max_s);
        continue;
      }
    }
    std::string error;
    const serial::SerialPort::ReadResult read = port_.Read(read_buffer_, kReadTimeoutMs, error);
    if (read.bytes > 0) {
      backoff_s = params_.reopen_initial_s;
      const std::int64_t receive_ns = NowNs();
      bool queued = false;
      decoder_->Feed(std::span<const std::uint8_t>(read_buffer_.data(), read.bytes),
                     [&](const serial::DecodedFrame& f) { queued |= OnFrame(f, receive_ns); });
      PublishDecoderCounts();
      if (queued) RequestProcess();  // emitted now, not at the next poll
    } else if (read.device_lost) {
      SetError(error);
      std::fprintf(stderr, "SerialTactile %s: %s; reopening\n", name().c_str(), error.c_str());
      failure_reported = true;
      CloseDevice(false);
      if (!WaitUnlessStopping(backoff_s)) break;
      backoff_s = std::min(backoff_s * 2, params_.reopen_max_s);
    }
  }
  CloseDevice(true);
}

bool SerialTactile::TryOpen(bool reopening) {
  std::string error;
  if (!port_.Open(params_.device, params_.baud, error)) {
    SetError(error);
    return false;
  }
  decoder_->Reset();
  sequence_gaps_.Reset();
  device_clock_->Reset();
  const std::vector<std::uint8_t> start = decoder_->StartCommand();
  if (!start.empty() && !port_.WriteAll(start, kCommandTimeoutMs, error)) {
    SetError(error);
    port_.Close();
    return false;
  }
  if (reopening) reconnects_.Add();
  device_open_.store(true, std::memory_order_release);
  if (reopening)
    std::fprintf(stderr, "SerialTactile %s: %s reopened\n", name().c_str(), params_.device.c_str());
  return true;
}

void SerialTactile::CloseDevice(bool send_stop) {
  if (!port_.is_open()) return;
  if (send_stop) {
    const std::vector<std::uint8_t> stop = decoder_->StopCommand();
    std::string error;
    if (!stop.empty() && port_.WriteAll(stop, kCommandTimeoutMs, error)) {
      port_.WaitOutputDrained(kCommandTimeoutMs);
    }
  }
  device_open_.store(false, std::memory_order_release);
  port_.Close();
}

bool SerialTactile::OnFrame(const serial::DecodedFrame& decoded, std::int64_t receive_ns) {
  const int taxels = decoded.rows * decoded.cols;
  if (decoded.rows < 1 || decoded.cols < 1 || taxels > kMaxTaxels) {
    metrics().bad_inputs.Add();
    return false;
  }
  if (decoded.has_sequence) lost_frames_.Add(sequence_gaps_.Next(decoded.sequence));
  scratch_.sensor_id = static_cast<std::uint32_t>(params_.sensor_id) + decoded.matrix;
  scratch_.rows = decoded.rows;
  scratch_.cols = decoded.cols;
  std::copy_n(decoded.values.begin(), taxels, scratch_.values.begin());
  const std::int64_t origin_ns =
      device_clock_->ToHostNs(decoded, receive_ns, decoder_->device_ticks_per_s());
  if (queue_->TryEmplace(QueuedFrame{scratch_, origin_ns})) return true;
  queue_drops_.Add();
  return false;
}

void SerialTactile::PublishDecoderCounts() {
  const serial::DecoderCounts& c = decoder_->counts();
  decoded_.RaiseTo(c.frames);
  garbage_bytes_.RaiseTo(c.garbage_bytes);
  bad_checksum_.RaiseTo(c.bad_checksum);
  bad_length_.RaiseTo(c.bad_length);
  bad_value_.RaiseTo(c.bad_value);
  other_packets_.RaiseTo(c.other_packets);
  const std::uint64_t bad = c.bad();
  if (bad > bad_reported_) metrics().bad_inputs.Add(bad - bad_reported_);
  bad_reported_ = bad;
}

}  // namespace vtp
