// SerialPort on real pseudo-terminals: raw 8N1 at the high standard rates, reads that
// return what is there within a timeout, writes, loss of the device (EIO), and errors
// that name the path and the errno text.

#include "stages/serial/serial_port.h"

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "tests/stages/serial/fake_device.h"

namespace vtp::serial {
namespace {

using testing::FakeDevice;

std::string ReadFor(SerialPort& port, std::size_t want, int timeout_ms) {
  std::string out;
  std::uint8_t buffer[4096];
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (out.size() < want && std::chrono::steady_clock::now() < until) {
    std::string error;
    const auto r = port.Read(buffer, 20, error);
    if (r.device_lost) break;
    out.append(reinterpret_cast<const char*>(buffer), r.bytes);
  }
  return out;
}

TEST(SerialPort, StandardRatesOnlyIncludingTheFastOnes) {
  for (int baud : {9600, 115200, 921600, 1000000, 2000000, 3000000}) {
    EXPECT_TRUE(IsSupportedBaud(baud)) << baud;
  }
  for (int baud : {0, -1, 12345, 250000, 3000001}) EXPECT_FALSE(IsSupportedBaud(baud)) << baud;
  FakeDevice device;
  for (int baud : {921600, 1000000, 2000000, 3000000}) {
    SerialPort port;
    std::string error;
    EXPECT_TRUE(port.Open(device.path(), baud, error)) << error;
  }
  SerialPort port;
  std::string error;
  EXPECT_FALSE(port.Open(device.path(), 250000, error));
  EXPECT_NE(error.find(device.path()), std::string::npos) << error;
  EXPECT_NE(error.find("baud 250000 is not a standard rate"), std::string::npos) << error;
  EXPECT_FALSE(port.is_open());
}

TEST(SerialPort, ErrorsNameThePathAndTheCause) {
  SerialPort port;
  std::string error;
  EXPECT_FALSE(port.Open("/nonexistent/ttyUSB7", 921600, error));
  EXPECT_EQ(error, "/nonexistent/ttyUSB7: open: No such file or directory");
  EXPECT_FALSE(port.Open("/dev/null", 921600, error));
  EXPECT_EQ(error, "/dev/null: not a terminal device: Inappropriate ioctl for device");
}

TEST(SerialPort, RawBytesBothWays) {
  FakeDevice device;
  SerialPort port;
  std::string error;
  ASSERT_TRUE(port.Open(device.path(), 921600, error)) << error;
  EXPECT_FALSE(port.low_latency());  // a pty has no ASYNC_LOW_LATENCY; not an error
  // CR, LF, NUL, 0xFF, ^C, ^S, ^Q, ^D: no translation, no signals, no flow control.
  const std::string bytes("a\r\nb\0\xff\x03\x13\x11\x04z", 12);
  ASSERT_TRUE(device.Write(bytes));
  EXPECT_EQ(ReadFor(port, bytes.size(), 2000), bytes);
  const std::string command("\x01\x02start\r\n", 9);
  ASSERT_TRUE(port.WriteAll({reinterpret_cast<const std::uint8_t*>(command.data()), command.size()},
                            100, error))
      << error;
  std::string received;
  for (int i = 0; i < 50 && received.size() < command.size(); ++i) {
    received += device.ReadReceived(20);
  }
  EXPECT_EQ(received, command);  // no echo, no output processing
}

TEST(SerialPort, ReadReturnsWithinItsTimeoutWhenSilent) {
  FakeDevice device;
  SerialPort port;
  std::string error;
  ASSERT_TRUE(port.Open(device.path(), 115200, error)) << error;
  std::uint8_t buffer[64];
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = port.Read(buffer, 30, error);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(r.bytes, 0u);
  EXPECT_FALSE(r.device_lost);
  EXPECT_GE(waited, std::chrono::milliseconds(25));
  EXPECT_LT(waited, std::chrono::milliseconds(500));
}

TEST(SerialPort, UnpluggedDeviceIsReportedLost) {
  FakeDevice device;
  SerialPort port;
  std::string error;
  ASSERT_TRUE(port.Open(device.path(), 921600, error)) << error;
  device.Unplug();
  std::uint8_t buffer[64];
  SerialPort::ReadResult r;
  for (int i = 0; i < 10 && !r.device_lost; ++i) r = port.Read(buffer, 50, error);
  EXPECT_TRUE(r.device_lost);
  EXPECT_NE(error.find(device.path()), std::string::npos) << error;
  EXPECT_FALSE(port.WriteAll({buffer, 4}, 50, error));
  port.Close();
  EXPECT_FALSE(port.Open(device.path(), 921600, error));  // the link dangles
  device.Plug();
  EXPECT_TRUE(port.Open(device.path(), 921600, error)) << error;
}

}  // namespace
}  // namespace vtp::serial
