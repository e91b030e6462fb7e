#pragma once
/// @file
/// SyncedDeviceClock: SerialTactile's DeviceClock from the device's own timestamps
/// (DeviceClockSync, pipeline/device_clock_sync.h): a frame's origin_ns is the estimated host time
/// at which the device sampled it, so latencies include the transport. Frames without a device time
/// fall back to their receive time. The estimator is made at the first stamped frame, with the
/// decoder's tick rate, and restarted when the device reopens.

#include <cstdint>
#include <memory>

#include "pipeline/device_clock_sync.h"
#include "stages/serial/serial_tactile.h"

namespace vtp::serial {

class SyncedDeviceClock final : public DeviceClock {
 public:
  /// `wrap_ticks`: the device time field wraps modulo this (0: it does not).
  explicit SyncedDeviceClock(std::uint64_t wrap_ticks) : wrap_ticks_(wrap_ticks) {}

  std::int64_t ToHostNs(const DecodedFrame& frame, std::int64_t receive_ns,
                        double ticks_per_s) override {
    if (!frame.has_device_time || ticks_per_s <= 0) return receive_ns;
    if (!sync_) {
      DeviceClockSync::Options options;
      options.ticks_per_s = ticks_per_s;
      options.wrap_ticks = wrap_ticks_;
      sync_ = std::make_unique<DeviceClockSync>(options);
    }
    return sync_->HostNs(frame.device_time_ticks, receive_ns);
  }
  void Reset() override {
    if (sync_) sync_->Reset();
  }
  const DeviceClockSync* sync() const { return sync_.get(); }

 private:
  std::uint64_t wrap_ticks_;
  std::unique_ptr<DeviceClockSync> sync_;
};

}  // namespace vtp::serial
