#pragma once
/// @file
/// SerialPort: a serial device (/dev/ttyUSB0, /dev/ttyACM0, a pty slave) opened raw for
/// a tactile stream: 8N1 at a standard baud rate (up to 3 000 000), no echo, no line
/// editing, no flow control, exclusive (TIOCEXCL), ASYNC_LOW_LATENCY where the driver
/// has it. The descriptor is non-blocking: Read waits with poll() for at most its
/// timeout and returns what is there, so the reader thread never hangs on a silent or
/// vanished device. Errors name the path and the errno text.

#include <cstdint>
#include <span>
#include <string>

namespace vtp::serial {

/// True for the baud rates termios has a constant for (50 … 4 000 000).
bool IsSupportedBaud(int baud);
/// Those rates, for error messages ("9600, 19200, …").
std::string SupportedBaudList();

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort() { Close(); }
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Opens and configures `path`; on failure returns false with `error` set (path, step,
  /// errno text) and leaves the port closed. Discards bytes received before the open.
  bool Open(const std::string& path, int baud, std::string& error);
  /// Drops unsent output (a vanished device never drains) and closes; idempotent.
  void Close();
  bool is_open() const { return fd_ >= 0; }
  /// Whether ASYNC_LOW_LATENCY was set (false on a pty, which has no such flag).
  bool low_latency() const { return low_latency_; }
  const std::string& path() const { return path_; }

  struct ReadResult {
    std::size_t bytes = 0;     ///< bytes placed in the buffer (0 on timeout or loss)
    bool device_lost = false;  ///< EOF, EIO, hang-up: close and reopen
  };
  /// Waits up to `timeout_ms` for input and reads what is there (at most buffer.size()).
  /// On loss, `error` says why.
  ReadResult Read(std::span<std::uint8_t> buffer, int timeout_ms, std::string& error);
  /// Writes all of `bytes`, waiting at most `timeout_ms` in all; false (with `error`)
  /// on a timeout or an error.
  bool WriteAll(std::span<const std::uint8_t> bytes, int timeout_ms, std::string& error);
  /// Waits up to `timeout_ms` for written bytes to leave (TIOCOUTQ reaches 0).
  void WaitOutputDrained(int timeout_ms) const;

 private:
  int fd_ = -1;
  bool low_latency_ = false;
  std::string path_;
};

}  // namespace vtp::serial
