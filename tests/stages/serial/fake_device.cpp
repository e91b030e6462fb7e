#include "tests/stages/serial/fake_device.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <stdexcept>

namespace vtp::serial::testing {
namespace {

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

[[noreturn]] void Fail(const std::string& what) {
  throw std::runtime_error("FakeDevice: " + what + ": " + std::strerror(errno));
}

}  // namespace

FakeDevice::FakeDevice() {
  char pattern[] = "/tmp/vtp_fake_serial_XXXXXX";
  if (::mkdtemp(pattern) == nullptr) Fail("mkdtemp");
  dir_ = pattern;
  link_path_ = dir_ + "/tty";
  OpenPty();
}

FakeDevice::~FakeDevice() {
  JoinStream(true);
  Unplug();
  ::unlink(link_path_.c_str());
  ::rmdir(dir_.c_str());
}

void FakeDevice::OpenPty() {
  int master = -1;
  int slave = -1;
  char name[128] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) Fail("openpty");
  termios tio{};
  ::tcgetattr(slave, &tio);
  ::cfmakeraw(&tio);  // no echo, no line editing before the code under test opens it
  ::tcsetattr(slave, TCSANOW, &tio);
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  master_fd_ = master;
  slave_fd_ = slave;
  slave_path_ = name;
  const std::string tmp = link_path_ + ".new";
  ::unlink(tmp.c_str());
  if (::symlink(slave_path_.c_str(), tmp.c_str()) != 0) Fail("symlink " + tmp);
  if (::rename(tmp.c_str(), link_path_.c_str()) != 0) Fail("rename " + tmp);
}

void FakeDevice::Unplug() {
  if (master_fd_ < 0) return;
  ::close(slave_fd_);
  ::close(master_fd_);
  slave_fd_ = master_fd_ = -1;
}

void FakeDevice::Plug() {
  if (master_fd_ >= 0) return;
  OpenPty();
}

bool FakeDevice::WriteAllUntil(std::string_view bytes, const std::atomic<bool>* abort) {
  std::size_t done = 0;
  std::int64_t last_progress = SteadyNs();
  while (done < bytes.size()) {
    if (master_fd_ < 0 || (abort != nullptr && abort->load(std::memory_order_acquire))) {
      return false;
    }
    const ssize_t n = ::write(master_fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      last_progress = SteadyNs();
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) return false;
    if (SteadyNs() - last_progress > 2'000'000'000) return false;
    pollfd p{master_fd_, POLLOUT, 0};
    ::poll(&p, 1, 20);
  }
  return true;
}

bool FakeDevice::Write(std::string_view bytes) { return WriteAllUntil(bytes, nullptr); }

void FakeDevice::StartStream(std::vector<DeviceWrite> writes, double rate_hz) {
  JoinStream(true);
  abort_stream_.store(false);
  writes_done_.store(0);
  stream_ = std::thread([this, writes = std::move(writes), rate_hz] {
    const auto period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
    const std::int64_t t0 = SteadyNs();
    std::int64_t pauses_ns = 0;
    for (std::size_t i = 0; i < writes.size(); ++i) {
      const std::int64_t due = t0 + static_cast<std::int64_t>(i) * period_ns + pauses_ns;
      const std::int64_t wait = due - SteadyNs();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
      if (!WriteAllUntil(writes[i].bytes, &abort_stream_)) break;
      writes_done_.fetch_add(1, std::memory_order_acq_rel);
      if (writes[i].pause_after_s > 0) {
        pauses_ns += static_cast<std::int64_t>(writes[i].pause_after_s * 1e9);
      }
    }
    stream_seconds_ = static_cast<double>(SteadyNs() - t0) * 1e-9;
  });
}

void FakeDevice::JoinStream(bool abort) {
  if (!stream_.joinable()) return;
  if (abort) abort_stream_.store(true, std::memory_order_release);
  stream_.join();
}

std::string FakeDevice::ReadReceived(int timeout_ms) {
  std::string out;
  if (master_fd_ < 0) return out;
  pollfd p{master_fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return out;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(master_fd_, buffer, sizeof buffer);
    if (n <= 0) break;
    out.append(buffer, static_cast<std::size_t>(n));
  }
  return out;
}

std::string FakeDevice::WithBitFlipped(std::string frame, std::size_t byte, int bit) {
  frame.at(byte) = static_cast<char>(frame.at(byte) ^ (1 << bit));
  return frame;
}

std::string FakeDevice::Truncated(const std::string& frame, std::size_t keep_bytes) {
  return frame.substr(0, keep_bytes);
}

std::string FakeDevice::Garbage(std::size_t bytes, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::string out(bytes, '\0');
  for (char& c : out) c = static_cast<char>(rng() & 0xff);
  return out;
}

}  // namespace vtp::serial::testing
