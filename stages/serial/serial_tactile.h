#pragma once
/// @file
/// SerialTactile: a tactile array on a serial line (USB-serial, CDC-ACM, a pty), decoded
/// by the FrameDecoder of its `protocol:` (stages/serial/decoder_factory.h).
///
/// A reader thread of its own opens the device (stages/serial/serial_port.h), reads
/// whatever arrives, feeds the decoder and pushes each good frame, stamped with the host
/// time at which its last bytes were read, into a lock-free SPSC queue; it never blocks
/// a graph thread. After each read that queued frames it asks for a Process call at once
/// (Stage::RequestProcess, which wakes a parked group), and the graph also polls the
/// queue every poll_period_s (the stage is a source with that period); Process emits
/// everything waiting, as far as blocking edges have room.
/// A full queue drops the newest frame (queue_drops). A device that is absent or
/// vanishes (EOF, EIO, hang-up) is closed and reopened after reopen_initial_s, doubling
/// to reopen_max_s; each successful reopen counts a reconnect and resets the decoder. Stop
/// sends the decoder's stop command, joins the thread and closes the device; a silent
/// device delays Stop by at most one read timeout (20 ms).
///
/// Frames: TactileFrame in raw counts, rows × cols as the decoder reports them, pitch_m
/// and layout from the parameters. A device with several matrices (DSACON32m) emits them
/// all on `frames`, matrix m as sensor_id + m. origin_ns is the DeviceClock's mapping of
/// the frame to host time (set_device_clock); the default is the receive time.
///
/// Counters: frames, garbage_bytes, bad_checksum, bad_length, bad_value, other_packets
/// (the decoder's), lost_frames (gaps in the device's sequence numbers, when it sends
/// them), queue_drops, reconnects; bad frames also count as bad_inputs.
///
///   tactile:
///     kind: SerialTactile
///     params: {device: /dev/ttyACM0, baud: 921600, protocol: csv, rows: 16, cols: 16}

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "pipeline/metrics.h"
#include "pipeline/ring_buffer.h"
#include "pipeline/stage.h"
#include "stages/serial/frame_decoder.h"
#include "stages/serial/sequence_gap.h"
#include "stages/serial/serial_port.h"
#include "stages/serial/serial_tactile_params.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

namespace serial {

/// Maps a frame's device time to host time (the graph clock's ns). Called on the reader
/// thread. A clock-sync estimator (device ticks → host ns) implements this.
class DeviceClock {
 public:
  virtual ~DeviceClock() = default;
  /// The host time at which `frame` was sampled; `receive_ns` is when its last byte was
  /// read, `ticks_per_s` the decoder's device_ticks_per_s() (0: no device time).
  virtual std::int64_t ToHostNs(const DecodedFrame& frame, std::int64_t receive_ns,
                                double ticks_per_s) = 0;
  /// The device was reopened: its clock may have restarted.
  virtual void Reset() {}
};

/// The default: the receive time.
class ReceiveTimeClock final : public DeviceClock {
 public:
  std::int64_t ToHostNs(const DecodedFrame&, std::int64_t receive_ns, double) override {
    return receive_ns;
  }
};

}  // namespace serial

class SerialTactile final : public StageOf<SerialTactile> {
 public:
  using Params = serial::SerialTactileParams;
  static constexpr std::string_view kKind = "SerialTactile";
  static constexpr std::string_view kDoc =
      "tactile array on a serial device (csv; dsacon32m, framed): own reader thread, "
      "reopens a vanished device, counts bad frames, lost frames and drops";

  /// @throws ConfigError when this build has no decoder for the protocol.
  explicit SerialTactile(const Params& p);
  ~SerialTactile() override;

  std::int64_t period_ns() const override { return poll_period_ns_; }
  /// Starts the reader thread (an absent device is retried, not an error).
  void Start() override;
  void Process() override;
  /// Stops and joins the reader thread, closes the device.
  void Stop() override;
  std::vector<NamedCount> ExtraCounters() const override;

  /// Before Start: replaces the receive-time stamping.
  void set_device_clock(std::unique_ptr<serial::DeviceClock> clock);
  /// Whether the device is open now (tests wait for it before writing).
  bool device_open() const { return device_open_.load(std::memory_order_acquire); }
  std::uint64_t frames_emitted() const { return emitted_.Get(); }
  std::uint64_t reconnects() const { return reconnects_.Get(); }
  std::uint64_t queue_drops() const { return queue_drops_.Get(); }
  std::uint64_t lost_frames() const { return lost_frames_.Get(); }
  /// The last open or read error (empty if none), for diagnostics.
  std::string last_error() const;

  OutputPort<TactileFrame> frames{*this, "frames"};

 private:
  struct QueuedFrame {
    TactileFrame frame;
    std::int64_t origin_ns = 0;
  };
  void ReaderLoop();
  bool TryOpen(bool reopening);
  void CloseDevice(bool send_stop);
  /// Queues one decoded frame; false when it was bad or the queue was full.
  bool OnFrame(const serial::DecodedFrame& decoded, std::int64_t receive_ns);
  void PublishDecoderCounts();
  void SetError(const std::string& error);
  /// Sleeps `seconds` unless Stop comes first; false when stopping.
  bool WaitUnlessStopping(double seconds);

  Params params_;
  std::int64_t poll_period_ns_;
  std::unique_ptr<serial::FrameDecoder> decoder_;
  std::unique_ptr<serial::DeviceClock> device_clock_;
  std::unique_ptr<SpscRing<QueuedFrame>> queue_;
  serial::SerialPort port_;
  serial::SequenceGapCounter sequence_gaps_;
  TactileFrame scratch_;
  std::vector<std::uint8_t> read_buffer_;
  std::thread reader_;
  std::atomic<bool> device_open_{false};
  std::atomic<bool> stopping_{false};
  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;
  mutable std::mutex error_mutex_;
  std::string last_error_;
  std::uint64_t bad_reported_ = 0;  // reader thread: decoder bad frames already counted
  Counter emitted_, decoded_, garbage_bytes_, bad_checksum_, bad_length_, bad_value_,
      other_packets_, lost_frames_, queue_drops_, reconnects_;
};

}  // namespace vtp
