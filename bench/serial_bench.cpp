// End-to-end latency of SerialTactile (stages/serial/serial_tactile.h) over a real
// pseudo-terminal, against a bare poll() + read() loop on the same kind of pty in the same
// run. A writer thread writes one framed u16 16×16 frame (sync A5 5A, u16 sequence,
// CRC-16; 518 bytes) to the pty master every 1/1900 s and keeps the steady-clock time
// taken just before each write(), by sequence number. The sequence also travels in the
// first two samples (low and high 16 bits), so an emitted TactileFrame names its write.
//
//   (a) peer:   a loop on the slave fd (poll, read, count bytes; nothing parsed) keeps the
//               time at which each frame's last byte was read.
//   (b) vtpipe: a SerialTactile on the slave's path (protocol framed, clock_sync false,
//               so origin = receive time), on the steady clock, driven as the executor
//               drives a source: Process at each deadline of poll_period_s (absolute
//               deadlines, timer slack 1 ns); latency = stamp_ns (emit) − write time.
//               origin_ns − write time (the reader thread's share) is shown beside it.
//
// Rounds alternate (a), (b) at poll 0.5 ms (the default), (b) at poll 0.1 ms, each on a
// fresh pty; the first 0.2 s of each run is not counted. Latencies are pooled per variant
// over the rounds; the goal (issue) is p99(b) ≤ 2 × p99(a). Always exits 0 once frames
// flowed (the goal is reported, not enforced); 1 when the pty or the stage fails.
//
//   serial_bench [--seconds=S (3)] [--rounds=N (3)] [--rate=HZ (1900)]
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/prctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/clock.h"
#include "pipeline/event_count.h"
#include "stages/serial/framed_decoder.h"
#include "stages/serial/serial_tactile.h"
#include "tests/stages/serial/framed_encoder.h"
#include "tests/testing/stage_harness.h"

namespace {

using vtp::serial::FramedCrc;
using vtp::serial::FramedInt;
using vtp::serial::FramedLayout;
using vtp::serial::FramedSample;

constexpr int kRows = 16;
constexpr int kCols = 16;
constexpr double kWarmupS = 0.2;
constexpr std::int64_t kNotSeen = -1;

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

[[noreturn]] void Fail(const std::string& what) {
  throw std::runtime_error(what + ": " + std::strerror(errno));
}

struct Options {
  double seconds = 3;
  int rounds = 3;
  double rate_hz = 1900;
};

Options ParseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      const std::string prefix = std::string(name) + "=";
      return a.rfind(prefix, 0) == 0 ? argv[i] + prefix.size() : nullptr;
    };
    if (const char* v = value("--seconds")) {
      o.seconds = std::atof(v);
    } else if (const char* v = value("--rounds")) {
      o.rounds = std::atoi(v);
    } else if (const char* v = value("--rate")) {
      o.rate_hz = std::atof(v);
    } else {
      std::fprintf(stderr, "usage: serial_bench [--seconds=S] [--rounds=N] [--rate=HZ]\n");
      std::exit(2);
    }
  }
  if (!(o.seconds > 0.5) || o.rounds < 1 || !(o.rate_hz > 0)) {
    std::fprintf(stderr, "serial_bench: need --seconds > 0.5, --rounds ≥ 1, --rate > 0\n");
    std::exit(2);
  }
  return o;
}

FramedLayout Layout() {
  FramedLayout l;
  l.sync = {0xA5, 0x5A};
  l.sequence = FramedInt::kU16;
  l.rows = kRows;
  l.cols = kCols;
  l.sample = FramedSample::kU16;
  l.crc = FramedCrc::kCrc16CcittFalse;
  return l;
}

/// The frames of one run, encoded before it starts (the writer does nothing but write).
std::vector<std::vector<std::uint8_t>> EncodeFrames(std::size_t n) {
  const FramedLayout layout = Layout();
  std::vector<std::vector<std::uint8_t>> frames(n);
  std::vector<double> samples(kRows * kCols);
  for (std::size_t i = 0; i < n; ++i) {
    samples[0] = static_cast<double>(i & 0xFFFF);
    samples[1] = static_cast<double>(i >> 16);
    for (std::size_t k = 2; k < samples.size(); ++k) samples[k] = (k * 37 + i) & 0xFFF;
    frames[i] = vtp::serial::test::FramedEncode(layout, i, 0, samples);
  }
  return frames;
}

/// A pty in raw mode: the master (non-blocking) for the writer, the slave for the peer or
/// held open (so the line stays up) while SerialTactile opens it by path.
struct Pty {
  int master = -1;
  int slave = -1;
  std::string slave_path;
  Pty() {
    char name[128] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) Fail("openpty");
    termios tio{};
    ::tcgetattr(slave, &tio);
    ::cfmakeraw(&tio);
    ::tcsetattr(slave, TCSANOW, &tio);
    ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
    ::fcntl(slave, F_SETFL, ::fcntl(slave, F_GETFL) | O_NONBLOCK);
    slave_path = name;
  }
  ~Pty() {
    ::close(slave);
    ::close(master);
  }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
};

/// Writes frames[i] at t0 + i / rate (catching up when late), keeping the time before
/// each write() in write_ns[i]; `done` is set at the end.
class Writer {
 public:
  Writer(int fd, const std::vector<std::vector<std::uint8_t>>& frames, double rate_hz,
         std::vector<std::int64_t>& write_ns)
      : thread_([this, fd, &frames, rate_hz, &write_ns] {
          ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
          const auto period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
          const std::int64_t t0 = SteadyNs() + 1'000'000;
          for (std::size_t i = 0; i < frames.size(); ++i) {
            const std::int64_t due = t0 + static_cast<std::int64_t>(i) * period_ns;
            const std::int64_t wait = due - SteadyNs();
            if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
            write_ns[i] = SteadyNs();
            if (!WriteAll(fd, frames[i])) {
              failed_.store(true);
              break;
            }
          }
          done_.store(true, std::memory_order_release);
        }) {}
  ~Writer() { thread_.join(); }
  bool done() const { return done_.load(std::memory_order_acquire); }
  bool failed() const { return failed_.load(); }

 private:
  static bool WriteAll(int fd, const std::vector<std::uint8_t>& bytes) {
    std::size_t off = 0;
    const std::int64_t give_up = SteadyNs() + 2'000'000'000;
    while (off < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + off, bytes.size() - off);
      if (n > 0) {
        off += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EINTR) return false;
      if (SteadyNs() > give_up) return false;
      pollfd p{fd, POLLOUT, 0};
      ::poll(&p, 1, 20);
    }
    return true;
  }

  std::atomic<bool> done_{false};
  std::atomic<bool> failed_{false};
  std::thread thread_;
};

/// How long after the writer's last frame a run waits for the rest.
constexpr std::int64_t kDrainNs = 300'000'000;

/// (a): frame i is complete when (i + 1) × frame bytes have been read.
void RunPeer(const std::vector<std::vector<std::uint8_t>>& frames, double rate_hz,
             std::vector<std::int64_t>& write_ns, std::vector<std::int64_t>& done_ns) {
  Pty pty;
  const std::size_t frame_bytes = frames[0].size();
  std::vector<std::uint8_t> buffer(16384);
  std::uint64_t total = 0;
  std::size_t next = 0;
  std::int64_t writer_done_at = -1;
  Writer writer(pty.master, frames, rate_hz, write_ns);
  while (next < frames.size()) {
    pollfd p{pty.slave, POLLIN, 0};
    const int ready = ::poll(&p, 1, 20);
    if (ready > 0) {
      const ssize_t n = ::read(pty.slave, buffer.data(), buffer.size());
      if (n > 0) {
        const std::int64_t now = SteadyNs();
        total += static_cast<std::uint64_t>(n);
        while (next < frames.size() && total >= (next + 1) * frame_bytes) done_ns[next++] = now;
        continue;
      }
    }
    if (writer.done()) {
      if (writer_done_at < 0) writer_done_at = SteadyNs();
      if (SteadyNs() - writer_done_at > kDrainNs) break;
    }
  }
  if (writer.failed()) throw std::runtime_error("peer: writing the pty master failed");
}

/// (b): SerialTactile on the slave's path, Process at each deadline of poll_period_s
/// and, with `wake`, whenever the stage asks for one (RequestProcess), parking between
/// as a group of the executor does. done_ns[i] = stamp_ns of frame i's TactileFrame,
/// origin_ns[i] its origin.
void RunStage(const std::vector<std::vector<std::uint8_t>>& frames, double rate_hz,
              double poll_period_s, bool wake, std::vector<std::int64_t>& write_ns,
              std::vector<std::int64_t>& done_ns, std::vector<std::int64_t>& origin_ns) {
  Pty pty;
  vtp::serial::SerialTactileParams p;
  p.device = pty.slave_path;
  p.protocol = "framed";
  p.rows = kRows;
  p.cols = kCols;
  p.framed_sync = "A5 5A";
  p.framed_sequence = "u16";
  p.framed_sample = "u16";
  p.framed_crc = "crc16";
  p.clock_sync = false;
  p.poll_period_s = poll_period_s;
  vtp::SerialTactile stage(p);
  vtp::testing::StageHarness harness(stage);
  vtp::SteadyClock steady;
  stage.set_clock(&steady);
  vtp::EventCount group_wake;  // the executor's per-group event count
  if (wake) stage.set_wake(&group_wake);
  harness.Watch<vtp::TactileFrame>("frames");
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);  // as the executor's group threads
  harness.Process();                         // Start: the reader thread opens the device
  const std::int64_t open_deadline = SteadyNs() + 5'000'000'000;
  while (!stage.device_open()) {
    if (SteadyNs() > open_deadline) {
      throw std::runtime_error("SerialTactile did not open " + p.device + ": " +
                               stage.last_error());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const std::int64_t period_ns = stage.period_ns();
  std::size_t received = 0;
  std::int64_t writer_done_at = -1;
  {
    Writer writer(pty.master, frames, rate_hz, write_ns);
    std::int64_t deadline = SteadyNs();
    while (received < frames.size()) {
      const std::int64_t now = SteadyNs();
      const bool early = now < deadline;
      if (early && !(wake && stage.process_requested())) {
        if (!wake) {
          std::this_thread::sleep_for(std::chrono::nanoseconds(deadline - now));
          continue;
        }
        // The executor's park (Executor::Idle): prepare, look again, wait to the deadline.
        const vtp::EventCount::Key key = group_wake.PrepareWait();
        if (stage.process_requested()) {
          group_wake.CancelWait(key);
        } else {
          group_wake.Wait(key, deadline - now);
        }
        continue;
      }
      stage.TakeProcessRequest();
      harness.Process();
      for (const auto& m : harness.Drain<vtp::TactileFrame>("frames")) {
        const auto seq = static_cast<std::size_t>(m.payload.values[0]) |
                         static_cast<std::size_t>(m.payload.values[1]) << 16;
        if (seq < frames.size() && done_ns[seq] == kNotSeen) {
          done_ns[seq] = m.stamp_ns;
          origin_ns[seq] = m.origin_ns;
          ++received;
        }
      }
      // The executor's pacing: the next deadline (kept when the call was asked for
      // early); more than a period behind, keep the phase.
      if (!early) deadline += period_ns;
      const std::int64_t after = SteadyNs();
      if (after - deadline >= period_ns) deadline += (after - deadline) / period_ns * period_ns;
      if (writer.done()) {
        if (writer_done_at < 0) writer_done_at = after;
        if (after - writer_done_at > kDrainNs) break;
      }
    }
    if (writer.failed()) throw std::runtime_error("stage: writing the pty master failed");
  }
  stage.Stop();
  if (stage.queue_drops() != 0 || stage.metrics().bad_inputs.Get() != 0) {
    std::printf("  note: stage counted %llu queue drops, %llu bad inputs\n",
                static_cast<unsigned long long>(stage.queue_drops()),
                static_cast<unsigned long long>(stage.metrics().bad_inputs.Get()));
  }
}

struct Stats {
  std::size_t n = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
};

Stats Summarize(std::vector<double> us) {
  Stats s;
  s.n = us.size();
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(us.size())));
    return us[std::min(us.size() - 1, k == 0 ? 0 : k - 1)];
  };
  s.p50_us = at(0.50);
  s.p99_us = at(0.99);
  s.max_us = us.back();
  return s;
}

struct Variant {
  std::string name;
  double poll_period_s = 0;  // 0: the peer
  bool wake = false;         // (b): Process also when the stage asks (RequestProcess)
  std::vector<double> pooled_us;
  std::vector<double> pooled_origin_us;  // (b): origin − write
  std::size_t expected = 0, missing = 0;
};

/// Latencies (µs) of the counted frames (after the warm-up); counts the missing ones.
void Collect(const std::vector<std::int64_t>& write_ns, const std::vector<std::int64_t>& done_ns,
             std::size_t first, std::vector<double>& out, std::size_t& missing) {
  for (std::size_t i = first; i < write_ns.size(); ++i) {
    if (done_ns[i] == kNotSeen || write_ns[i] == kNotSeen) {
      ++missing;
      continue;
    }
    out.push_back(static_cast<double>(done_ns[i] - write_ns[i]) * 1e-3);
  }
}

/// `peer_p99_us` > 0: the p99 ratio to the same round's peer is shown.
void PrintRow(const std::string& round, const std::string& name, const Stats& s,
              std::size_t missing, double peer_p99_us) {
  std::printf("| %-6s | %-32s | %7zu | %7zu | %8.1f | %8.1f | %8.1f |", round.c_str(), name.c_str(),
              s.n, missing, s.p50_us, s.p99_us, s.max_us);
  if (peer_p99_us > 0) {
    std::printf(" %7.2f |\n", s.p99_us / peer_p99_us);
  } else {
    std::printf("       - |\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = ParseOptions(argc, argv);
  const auto n = static_cast<std::size_t>(o.seconds * o.rate_hz);
  const auto first = static_cast<std::size_t>(kWarmupS * o.rate_hz);
  const std::vector<std::vector<std::uint8_t>> frames = EncodeFrames(n);
  std::printf(
      "serial_bench: framed u16 %dx%d (%zu bytes) at %.0f Hz over a pty, %.1f s per run, "
      "%d rounds, first %.1f s of each run not counted; latency from before write() (us)\n\n",
      kRows, kCols, frames[0].size(), o.rate_hz, o.seconds, o.rounds, kWarmupS);
  std::vector<Variant> variants = {
      {"(a) bare poll+read", 0, false, {}, {}, 0, 0},
      {"(b) vtpipe wake, poll 0.5 ms", 0.0005, true, {}, {}, 0, 0},
      {"(b) vtpipe no wake, poll 0.5 ms", 0.0005, false, {}, {}, 0, 0},
      {"(b) vtpipe no wake, poll 0.1 ms", 0.0001, false, {}, {}, 0, 0}};
  std::printf(
      "| round  | variant                          | frames  | missing | p50      | p99      | max "
      "     "
      "| p99/(a) |\n");
  std::printf(
      "|--------|----------------------------------|--------:|--------:|---------:|---------:|-----"
      "----:"
      "|--------:|\n");
  try {
    for (int r = 0; r < o.rounds; ++r) {
      double peer_p99_us = 0;
      for (Variant& v : variants) {
        std::vector<std::int64_t> write_ns(n, kNotSeen), done_ns(n, kNotSeen),
            origin_ns(n, kNotSeen);
        if (v.poll_period_s == 0) {
          RunPeer(frames, o.rate_hz, write_ns, done_ns);
        } else {
          RunStage(frames, o.rate_hz, v.poll_period_s, v.wake, write_ns, done_ns, origin_ns);
        }
        std::vector<double> us;
        std::size_t missing = 0;
        Collect(write_ns, done_ns, first, us, missing);
        v.expected += n - first;
        v.missing += missing;
        v.pooled_us.insert(v.pooled_us.end(), us.begin(), us.end());
        if (v.poll_period_s > 0) {
          std::size_t ignored = 0;
          Collect(write_ns, origin_ns, first, v.pooled_origin_us, ignored);
        }
        const Stats stats = Summarize(us);
        if (v.poll_period_s == 0) peer_p99_us = stats.p99_us;
        PrintRow(std::to_string(r + 1), v.name, stats, missing,
                 v.poll_period_s == 0 ? 0 : peer_p99_us);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "serial_bench: %s\n", e.what());
    return 1;
  }
  std::printf("\npooled over %d rounds (us):\n\n", o.rounds);
  std::printf(
      "| variant                                  | frames  | missing | p50      | p99      | max  "
      "    |\n");
  std::printf(
      "|------------------------------------------|--------:|--------:|---------:|---------:|------"
      "---:|"
      "\n");
  auto pooled_row = [](const std::string& name, const Stats& s, std::size_t missing) {
    std::printf("| %-40s | %7zu | %7zu | %8.1f | %8.1f | %8.1f |\n", name.c_str(), s.n, missing,
                s.p50_us, s.p99_us, s.max_us);
  };
  std::vector<Stats> pooled;
  for (const Variant& v : variants) {
    pooled.push_back(Summarize(v.pooled_us));
    pooled_row(v.name + (v.poll_period_s > 0 ? " (emit)" : " (read)"), pooled.back(), v.missing);
    if (v.poll_period_s > 0) {
      pooled_row("    its origin (reader thread)", Summarize(v.pooled_origin_us), v.missing);
    }
  }
  if (std::any_of(pooled.begin(), pooled.end(), [](const Stats& s) { return s.n == 0; })) {
    std::fprintf(stderr, "serial_bench: no frames measured\n");
    return 1;
  }
  std::printf("\n");
  for (std::size_t i = 1; i < variants.size(); ++i) {
    const double ratio = pooled[i].p99_us / pooled[0].p99_us;
    const double p50_ratio = pooled[i].p50_us / pooled[0].p50_us;
    std::printf("%s: p99 ratio to (a) %.2f (p50 ratio %.2f); goal p99 <= 2x (a): %s\n",
                variants[i].name.c_str(), ratio, p50_ratio, ratio <= 2.0 ? "MET" : "NOT MET");
  }
  return 0;
}
