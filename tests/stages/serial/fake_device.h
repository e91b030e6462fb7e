#pragma once
/// @file
/// FakeDevice: a serial device for tests, on a real pseudo-terminal. It owns the pty
/// master and a symbolic link `path()` to the slave, which the code under test opens as
/// it would /dev/ttyUSB0. A stream thread writes byte frames at a rate (each entry may
/// be a good frame, garbage, a bit-flipped, truncated or oversize frame, and may be
/// followed by a pause). Unplug() closes the master, so reads of the slave fail with
/// EIO as on a vanished USB device; Plug() makes a new pty and repoints the link to its
/// slave (pty slave names change, the link does not). Not for concurrent Unplug/Plug
/// while a stream runs.

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace vtp::serial::testing {

/// One write of the device: bytes (a frame, or garbage), then an optional silence.
struct DeviceWrite {
  std::string bytes;
  double pause_after_s = 0;
};

class FakeDevice {
 public:
  /// Makes a pty in a fresh temporary directory, linked as <dir>/tty.
  FakeDevice();
  ~FakeDevice();
  FakeDevice(const FakeDevice&) = delete;
  FakeDevice& operator=(const FakeDevice&) = delete;

  /// The link the code under test opens.
  const std::string& path() const { return link_path_; }
  /// The current pty slave (/dev/pts/N).
  const std::string& slave_path() const { return slave_path_; }
  bool plugged() const { return master_fd_ >= 0; }

  /// Writes all of `bytes` now; false after 2 s without progress or when unplugged.
  bool Write(std::string_view bytes);
  /// Starts a thread writing writes[i] at t0 + i / rate_hz (catching up when late).
  void StartStream(std::vector<DeviceWrite> writes, double rate_hz);
  /// Waits for the stream to end (or stops it early with `abort`).
  void JoinStream(bool abort = false);
  std::uint64_t writes_done() const { return writes_done_.load(std::memory_order_acquire); }
  /// Seconds the last stream took from its first write to the end of its last.
  double stream_seconds() const { return stream_seconds_; }

  /// Reads what the code under test wrote to the device, waiting up to timeout_ms.
  std::string ReadReceived(int timeout_ms);

  /// Closes the master (and the slave this object holds): the slave reads EIO.
  void Unplug();
  /// A new pty; the link now points to its slave.
  void Plug();

  // Builders of bad frames.
  static std::string WithBitFlipped(std::string frame, std::size_t byte, int bit);
  static std::string Truncated(const std::string& frame, std::size_t keep_bytes);
  static std::string Garbage(std::size_t bytes, std::uint32_t seed);

 private:
  void OpenPty();
  bool WriteAllUntil(std::string_view bytes, const std::atomic<bool>* abort);

  std::string dir_;
  std::string link_path_;
  std::string slave_path_;
  int master_fd_ = -1;
  int slave_fd_ = -1;  // held so the line stays up until the code under test opens it
  std::thread stream_;
  std::atomic<bool> abort_stream_{false};
  std::atomic<std::uint64_t> writes_done_{0};
  double stream_seconds_ = 0;
};

}  // namespace vtp::serial::testing
