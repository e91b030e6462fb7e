#include "stages/serial/serial_port.h"

#include <fcntl.h>
#include <linux/serial.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace vtp::serial {
namespace {

struct BaudEntry {
  int baud;
  speed_t constant;
};

constexpr BaudEntry kBauds[] = {
    {50, B50},           {75, B75},           {110, B110},         {134, B134},
    {150, B150},         {200, B200},         {300, B300},         {600, B600},
    {1200, B1200},       {1800, B1800},       {2400, B2400},       {4800, B4800},
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000},
    {3500000, B3500000}, {4000000, B4000000},
};

bool BaudConstant(int baud, speed_t& out) {
  for (const BaudEntry& e : kBauds) {
    if (e.baud == baud) {
      out = e.constant;
      return true;
    }
  }
  return false;
}

std::string Failure(const std::string& path, const char* step, int err) {
  return path + ": " + step + ": " + std::strerror(err);
}

std::int64_t SteadyMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

bool IsSupportedBaud(int baud) {
  speed_t unused;
  return BaudConstant(baud, unused);
}

std::string SupportedBaudList() {
  std::string list;
  for (const BaudEntry& e : kBauds) list += (list.empty() ? "" : ", ") + std::to_string(e.baud);
  return list;
}

bool SerialPort::Open(const std::string& path, int baud, std::string& error) {
  Close();
  path_ = path;
  speed_t speed;
  if (!BaudConstant(baud, speed)) {
    error = path + ": baud " + std::to_string(baud) + " is not a standard rate (" +
            SupportedBaudList() + ")";
    return false;
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = Failure(path, "open", errno);
    return false;
  }
  auto fail = [&](const char* step) {
    error = Failure(path, step, errno);
    ::close(fd);
    return false;
  };
  if (!::isatty(fd)) {
    errno = ENOTTY;
    return fail("not a terminal device");
  }
  if (::ioctl(fd, TIOCEXCL) != 0) return fail("TIOCEXCL (exclusive access)");
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return fail("tcgetattr");
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;  // with O_NONBLOCK and poll(): read returns what is there
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0) {
    return fail("cfsetspeed");
  }
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) return fail("tcsetattr");
  low_latency_ = false;
  serial_struct serial{};
  if (::ioctl(fd, TIOCGSERIAL, &serial) == 0) {
    serial.flags |= ASYNC_LOW_LATENCY;
    low_latency_ = ::ioctl(fd, TIOCSSERIAL, &serial) == 0;
  }  // else ENOTTY / EINVAL: a pty or a USB CDC driver without the flag; not an error
  ::tcflush(fd, TCIFLUSH);  // bytes from before the open carry no usable receive time
  fd_ = fd;
  return true;
}

void SerialPort::Close() {
  if (fd_ < 0) return;
  ::tcflush(fd_, TCOFLUSH);  // else close() may wait for a drain that never comes
  ::close(fd_);
  fd_ = -1;
  low_latency_ = false;
}

SerialPort::ReadResult SerialPort::Read(std::span<std::uint8_t> buffer, int timeout_ms,
                                        std::string& error) {
  if (fd_ < 0) return {0, true};
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return {};
    error = Failure(path_, "poll", errno);
    return {0, true};
  }
  if (ready == 0) return {};
  const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
  if (n > 0) return {static_cast<std::size_t>(n), false};
  if (n == 0) {
    error = path_ + ": end of file (device closed)";
    return {0, true};
  }
  if (errno == EAGAIN || errno == EINTR) {
    if ((p.revents & (POLLHUP | POLLERR | POLLNVAL)) == 0) return {};
    error = path_ + ": hang-up";
    return {0, true};
  }
  error = Failure(path_, "read", errno);
  return {0, true};
}

bool SerialPort::WriteAll(std::span<const std::uint8_t> bytes, int timeout_ms, std::string& error) {
  if (fd_ < 0) {
    error = path_ + ": write: not open";
    return false;
  }
  const std::int64_t until = SteadyMs() + timeout_ms;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      error = Failure(path_, "write", errno);
      return false;
    }
    const std::int64_t left = until - SteadyMs();
    if (left <= 0) {
      error = path_ + ": write: timed out after " + std::to_string(timeout_ms) + " ms";
      return false;
    }
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left));
  }
  return true;
}

void SerialPort::WaitOutputDrained(int timeout_ms) const {
  if (fd_ < 0) return;
  const std::int64_t until = SteadyMs() + timeout_ms;
  int pending = 0;
  while (::ioctl(fd_, TIOCOUTQ, &pending) == 0 && pending > 0 && SteadyMs() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace vtp::serial
