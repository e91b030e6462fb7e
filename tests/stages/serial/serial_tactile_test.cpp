// SerialTactile against a fake device on a real pty, driven through the stage harness
// as the executor drives a source (Process at each poll): every good frame arrives once,
// in order, with its values; every bad line is counted; a vanished device is reopened;
// Stop never hangs; a slow graph costs counted queue drops; 16×16 csv at 1.9 kHz for
// 10 s loses nothing.

#include "stages/serial/serial_tactile.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "stages/serial/decoder_factory.h"
#include "tests/stages/serial/csv_test_frames.h"
#include "tests/stages/serial/dsacon32m_encoder.h"
#include "tests/stages/serial/fake_device.h"
#include "tests/stages/serial/framed_encoder.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

using serial::testing::CsvTestFrame;
using serial::testing::CsvTestFrameIndex;
using serial::testing::DeviceWrite;
using serial::testing::FakeDevice;
using Clock = std::chrono::steady_clock;

// Whether this build runs under a sanitizer: its slowdown (5-15x) makes a stage miss a
// real-time rate, which is no fault of the code; the rate tests run in the normal build.
constexpr bool kSanitized =
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
    true;
#else
    false;
#endif

std::uint64_t Counter(const Stage& s, std::string_view name) {
  for (const auto& c : s.ExtraCounters()) {
    if (c.name == name) return c.value;
  }
  ADD_FAILURE() << "no counter " << name;
  return 0;
}

template <class Predicate>
bool WaitUntil(Predicate done, double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (Clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

struct Rig {
  explicit Rig(serial::SerialTactileParams p)
      : stage(WithDevice(std::move(p), device)), harness(stage, 1024) {
    harness.Watch<TactileFrame>("frames");
    harness.Process();  // Start: the reader thread opens the device
  }
  static serial::SerialTactileParams WithDevice(serial::SerialTactileParams p,
                                                const FakeDevice& d) {
    if (p.device == serial::SerialTactileParams{}.device) p.device = d.path();
    return p;
  }
  bool WaitOpen(bool open = true) {
    return WaitUntil([&] { return stage.device_open() == open; }, 5);
  }
  /// Polls as the executor would (every 0.5 ms) until `want` frames came out in all.
  void Collect(std::size_t want, double timeout_s = 10) {
    WaitUntil(
        [&] {
          harness.Process();
          for (auto& m : harness.Drain<TactileFrame>("frames")) {
            indices.push_back(CsvTestFrameIndex(m.payload));
            last = m;
          }
          if (indices.size() >= want) return true;
          std::this_thread::sleep_for(std::chrono::microseconds(500));
          return false;
        },
        timeout_s);
  }
  const std::vector<std::int64_t>& Indices() const { return indices; }
  FakeDevice device;
  SerialTactile stage;
  testing::StageHarness harness;
  /// The frame indices received, -1 for a frame whose values differ from those sent.
  std::vector<std::int64_t> indices;
  Message<TactileFrame> last;
};

std::vector<std::int64_t> Iota(std::int64_t from, std::int64_t to) {
  std::vector<std::int64_t> out;
  for (std::int64_t i = from; i < to; ++i) out.push_back(i);
  return out;
}

serial::SerialTactileParams Params16x16() {
  serial::SerialTactileParams p;
  p.rows = 16;
  p.cols = 16;
  p.reopen_initial_s = 0.01;
  p.reopen_max_s = 0.05;
  return p;
}

TEST(SerialTactile, ParameterRules) {
  auto with = [](auto change) {
    serial::SerialTactileParams p;
    change(p);
    return p;
  };
  EXPECT_CONFIG_ERROR(ValidateParams(with([](auto& p) { p.baud = 250000; })), "baud",
                      "a standard baud rate");
  EXPECT_CONFIG_ERROR(ValidateParams(with([](auto& p) { p.protocol = "modbus"; })), "protocol",
                      "dsacon32m");
  EXPECT_CONFIG_ERROR(ValidateParams(with([](auto& p) { p.queue_capacity = 100; })),
                      "queue_capacity", "power of two");
  EXPECT_CONFIG_ERROR(ValidateParams(with([](auto& p) { p.reopen_max_s = 0.01; })), "reopen_max_s",
                      "reopen_initial_s");
  EXPECT_CONFIG_ERROR(ValidateParams(with([](auto& p) { p.rows = p.cols = 33; })), "cols",
                      "at most 1024 taxels");
  EXPECT_CONFIG_ERROR(ValidateParams(with([](auto& p) {
                        p.protocol = "framed";
                        p.framed_sync = "A5 ZZ";
                      })),
                      "framed_sync", "not hex bytes");
  EXPECT_CONFIG_ERROR(ValidateParams(with([](auto& p) {
                        p.protocol = "dsacon32m";
                        p.dsacon_matrices = "14x6 13by6";
                      })),
                      "dsacon_matrices", "\"13by6\" is not ROWSxCOLS");
}

TEST(SequenceGapCounter, GapsWrapsAndRestarts) {
  serial::SequenceGapCounter c;
  EXPECT_EQ(c.Next(10), 0u);
  EXPECT_EQ(c.Next(11), 0u);
  EXPECT_EQ(c.Next(15), 3u);
  EXPECT_EQ(c.Next(15), 0u);  // a repeat
  EXPECT_EQ(c.Next(250), 234u);
  EXPECT_EQ(c.Next(2), 7u);  // 8-bit wrap: 251..255, 0, 1 lost
  c.Reset();
  EXPECT_EQ(c.Next(65534), 0u);
  EXPECT_EQ(c.Next(1), 2u);  // 16-bit wrap: 65535, 0
  EXPECT_EQ(c.Next(0xFFFFFFFEu), 0xFFFFFFFCu);
  EXPECT_EQ(c.Next(0), 1u);  // 32-bit wrap
  EXPECT_EQ(c.Next(40), 39u);
  EXPECT_EQ(c.Next(3), 0u);  // back from the lower half: the device restarted its counter
  EXPECT_EQ(c.restarts(), 1u);
}

TEST(SerialTactile, GoodFramesArriveOnceInOrderWithTheirValues) {
  serial::SerialTactileParams p = Params16x16();
  p.sensor_id = 7;
  p.pitch_m = 0.004;
  p.layout = "cylinder";
  p.radius_m = 0.01;
  Rig rig(p);
  ASSERT_TRUE(rig.WaitOpen()) << rig.stage.last_error();
  std::vector<DeviceWrite> writes;
  for (std::uint32_t i = 0; i < 400; ++i) writes.push_back({CsvTestFrame(i, 256)});
  rig.device.StartStream(std::move(writes), 1000);
  rig.Collect(400);
  rig.device.JoinStream();
  EXPECT_EQ(rig.Indices(), Iota(0, 400));
  const TactileFrame& f = rig.last.payload;
  EXPECT_EQ(f.sensor_id, 7u);
  EXPECT_EQ(f.rows, 16);
  EXPECT_EQ(f.cols, 16);
  EXPECT_EQ(f.pitch_m, 0.004);
  EXPECT_EQ(f.unit, TactileUnit::kRawCounts);
  EXPECT_EQ(f.layout, TactileLayout::kCylinder);
  EXPECT_EQ(f.radius_m, 0.01);
  EXPECT_EQ(Counter(rig.stage, "frames"), 400u);
  EXPECT_EQ(rig.stage.metrics().bad_inputs.Get(), 0u);
  EXPECT_EQ(Counter(rig.stage, "reconnects"), 0u);
}

TEST(SerialTactile, EveryBadLineIsCountedAndTheGoodOnesStillArrive) {
  serial::SerialTactileParams p = Params16x16();
  p.csv_max_line_bytes = 4096;
  Rig rig(p);
  ASSERT_TRUE(rig.WaitOpen()) << rig.stage.last_error();
  std::vector<DeviceWrite> writes;
  int bad_value = 0, bad_length = 0;
  for (std::uint32_t i = 0; i < 300; ++i) {
    const std::string frame = CsvTestFrame(i, 256);
    writes.push_back({frame, i % 50 == 49 ? 0.05 : 0});  // now and then the device pauses
    if (i % 10 != 5) continue;
    const std::string bad = CsvTestFrame(100000 + i, 256);
    switch ((i / 10) % 5) {
      case 0: {  // garbage without a newline in it, then one
        std::string g = FakeDevice::Garbage(60, i);
        for (char& c : g) c = c == '\n' ? '#' : c;
        writes.push_back({g + "\n"});
        ++bad_value;
        break;
      }
      case 1:  // a digit turned into a letter
        writes.push_back({FakeDevice::WithBitFlipped(bad, 0, 6)});
        ++bad_value;
        break;
      case 2:  // cut short, then the line ends
        writes.push_back({FakeDevice::Truncated(bad, 300) + "\n"});
        ++bad_value;
        break;
      case 3:  // far too long
        writes.push_back({std::string(5000, '1') + "\r\n"});
        ++bad_length;
        break;
      default:  // a frame with one value too many
        writes.push_back({"1," + bad});
        ++bad_value;
        break;
    }
  }
  rig.device.StartStream(std::move(writes), 2000);
  rig.Collect(300);
  rig.device.JoinStream();
  WaitUntil([&] { return rig.stage.metrics().bad_inputs.Get() >= 30; }, 2);
  EXPECT_EQ(rig.Indices(), Iota(0, 300));
  EXPECT_EQ(Counter(rig.stage, "bad_value"), static_cast<std::uint64_t>(bad_value));
  EXPECT_EQ(Counter(rig.stage, "bad_length"), static_cast<std::uint64_t>(bad_length));
  EXPECT_EQ(rig.stage.metrics().bad_inputs.Get(), 30u);
}

class DeviceTicksToNs final : public serial::DeviceClock {
 public:
  std::int64_t ToHostNs(const serial::DecodedFrame& f, std::int64_t, double ticks_per_s) override {
    return static_cast<std::int64_t>(static_cast<double>(f.device_time_ticks) * 1e9 / ticks_per_s);
  }
};

TEST(SerialTactile, DeviceTimeReachesTheDeviceClockHook) {
  serial::SerialTactileParams p = Params16x16();
  p.csv_device_time_column = true;
  p.csv_device_ticks_per_s = 1e6;
  FakeDevice device;
  p.device = device.path();
  SerialTactile stage(p);
  stage.set_device_clock(std::make_unique<DeviceTicksToNs>());  // instead of clock_sync's
  testing::StageHarness harness(stage);
  harness.Watch<TactileFrame>("frames");
  harness.Process();
  ASSERT_TRUE(WaitUntil([&] { return stage.device_open(); }, 5));
  for (std::uint32_t i = 0; i < 5; ++i) ASSERT_TRUE(device.Write(CsvTestFrame(i, 256, 1000 * i)));
  std::vector<Message<TactileFrame>> got;
  WaitUntil(
      [&] {
        harness.Process();
        for (auto& m : harness.Drain<TactileFrame>("frames")) got.push_back(m);
        return got.size() >= 5;
      },
      5);
  ASSERT_EQ(got.size(), 5u);
  for (std::uint32_t i = 0; i < 5; ++i) {
    EXPECT_EQ(got[i].origin_ns, 1'000'000 * static_cast<std::int64_t>(i));  // µs ticks → ns
    EXPECT_EQ(CsvTestFrameIndex(got[i].payload), i);
  }
}

TEST(SerialTactile, DeviceTimestampsGiveOriginsOnTheDevicesClock) {
  // With clock_sync (the default) a frame's origin is the estimated host time at which
  // the device sampled it (pipeline/device_clock_sync.h): frames stamped every 2 ms of
  // device time come out 2 ms apart once the estimate settled, whatever the jitter of
  // the pty, and never after they were read. On the steady clock, as in a real-time run.
  serial::SerialTactileParams p = Params16x16();
  p.csv_device_time_column = true;
  p.csv_device_ticks_per_s = 1e6;
  FakeDevice device;
  p.device = device.path();
  SerialTactile stage(p);
  testing::StageHarness harness(stage);
  SteadyClock steady;
  stage.set_clock(&steady);
  harness.Watch<TactileFrame>("frames");
  harness.Process();
  ASSERT_TRUE(WaitUntil([&] { return stage.device_open(); }, 5));
  constexpr std::uint32_t kFrames = 1500;  // 3 s at 500 Hz
  std::vector<DeviceWrite> writes;
  for (std::uint32_t i = 0; i < kFrames; ++i) writes.push_back({CsvTestFrame(i, 256, 2000 * i)});
  device.StartStream(std::move(writes), 500);
  std::vector<std::int64_t> origins;
  WaitUntil(
      [&] {
        harness.Process();
        for (auto& m : harness.Drain<TactileFrame>("frames")) {
          EXPECT_LE(m.origin_ns, m.stamp_ns);
          origins.push_back(m.origin_ns);
        }
        std::this_thread::sleep_for(std::chrono::microseconds(500));
        return origins.size() >= kFrames;
      },
      30);
  device.JoinStream();
  ASSERT_EQ(origins.size(), kFrames);
  std::vector<double> error_us;
  for (std::size_t i = 1000; i < kFrames; ++i) {  // after 2 s
    error_us.push_back(std::abs((origins[i] - origins[i - 1]) * 1e-3 - 2000.0));
  }
  std::sort(error_us.begin(), error_us.end());
  const double p99_us = error_us[error_us.size() * 99 / 100];
  std::printf("origin spacing after 2 s: p99 within %.2f us, all within %.2f us of the 2 ms\n",
              p99_us, error_us.back());
  // Each spacing is the device's 2 ms but where the fit's line moves to another hull edge
  // (a few times a second; a step of tens of µs when a loaded machine delays every frame).
  EXPECT_LT(p99_us, 50.0);
  EXPECT_LT(error_us.back(), 500.0);
}

std::vector<DeviceWrite> Frames(std::uint32_t from, std::uint32_t to) {
  std::vector<DeviceWrite> writes;
  for (std::uint32_t i = from; i < to; ++i) writes.push_back({CsvTestFrame(i, 256)});
  return writes;
}

TEST(SerialTactile, ReopensAVanishedDeviceAndFramesFlowAgain) {
  Rig rig(Params16x16());
  ASSERT_TRUE(rig.WaitOpen()) << rig.stage.last_error();
  for (std::uint32_t round = 0; round < 3; ++round) {
    rig.device.StartStream(Frames(100 * round, 100 * round + 100), 2000);
    rig.Collect(100 * round + 100);
    rig.device.JoinStream();
    rig.device.Unplug();  // the slave now reads EIO, then the link dangles
    ASSERT_TRUE(rig.WaitOpen(false));
    std::this_thread::sleep_for(std::chrono::milliseconds(30 * round));  // failed reopens
    rig.device.Plug();
    ASSERT_TRUE(rig.WaitOpen()) << rig.stage.last_error();
    EXPECT_EQ(rig.stage.reconnects(), round + 1);
  }
  rig.device.StartStream(Frames(300, 400), 2000);
  rig.Collect(400);
  EXPECT_EQ(rig.Indices(), Iota(0, 400));
  EXPECT_EQ(rig.stage.metrics().bad_inputs.Get(), 0u);
}

TEST(SerialTactile, StopIsPromptWithASilentOrVanishedOrAbsentDevice) {
  for (const bool vanish : {false, true}) {
    auto rig = std::make_unique<Rig>(Params16x16());
    ASSERT_TRUE(rig->WaitOpen()) << vanish;
    if (vanish) rig->device.Unplug();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (vanish) {
      EXPECT_THAT(rig->stage.last_error(), ::testing::HasSubstr(rig->device.path()));
    }
    const auto t0 = Clock::now();
    rig->stage.Stop();
    EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(300)) << vanish;
    EXPECT_FALSE(rig->stage.device_open());
  }
  // A path that never existed: not an error at Start, retried, named in last_error.
  serial::SerialTactileParams p = Params16x16();
  p.device = "/nonexistent/ttyACM9";
  SerialTactile stage(p);
  testing::StageHarness harness(stage);
  harness.Process();
  EXPECT_TRUE(WaitUntil([&] { return !stage.last_error().empty(); }, 2));
  EXPECT_EQ(stage.last_error(), "/nonexistent/ttyACM9: open: No such file or directory");
  const auto t0 = Clock::now();
  stage.Stop();
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(300));
}

TEST(SerialTactile, AGraphThatDoesNotKeepUpCostsCountedQueueDrops) {
  serial::SerialTactileParams p = Params16x16();
  p.queue_capacity = 8;
  Rig rig(p);
  ASSERT_TRUE(rig.WaitOpen());
  rig.device.StartStream(Frames(0, 50), 5000);  // nobody polls meanwhile
  rig.device.JoinStream();
  ASSERT_TRUE(WaitUntil([&] { return Counter(rig.stage, "decoded_frames") == 50; }, 5));
  rig.Collect(8, 0.2);
  EXPECT_EQ(rig.Indices(), Iota(0, 8));  // the oldest kept, the newest dropped
  EXPECT_EQ(rig.stage.queue_drops(), 42u);
}

TEST(SerialTactile, Csv16x16At1900HzFor10sLosesNothing) {
  if (kSanitized) GTEST_SKIP() << "a real-time rate test: run in the build without sanitizers";
  constexpr std::uint32_t kFrames = 19000;
  Rig rig(Params16x16());
  ASSERT_TRUE(rig.WaitOpen());
  std::size_t bytes = 0;
  std::vector<DeviceWrite> writes = Frames(0, kFrames);
  for (const auto& w : writes) bytes += w.bytes.size();
  rig.device.StartStream(std::move(writes), 1900);
  rig.Collect(kFrames, 120);
  rig.device.JoinStream();
  const double seconds = rig.device.stream_seconds();
  std::printf("csv 16x16: %u frames, %.1f MB in %.2f s: %.0f frames/s, %.2f MB/s\n", kFrames,
              static_cast<double>(bytes) * 1e-6, seconds, kFrames / seconds,
              static_cast<double>(bytes) * 1e-6 / seconds);
  EXPECT_EQ(rig.Indices(), Iota(0, kFrames));
  EXPECT_EQ(rig.stage.queue_drops(), 0u);
  EXPECT_EQ(rig.stage.metrics().bad_inputs.Get(), 0u);
  EXPECT_EQ(rig.stage.lost_frames(), 0u);
}

namespace binary {

using serial::test::DsaconEncodeFrame;
using serial::test::FramedEncode;

std::vector<double> Samples(std::uint32_t index, int taxels) {
  std::vector<double> v;
  for (int k = 0; k < taxels; ++k) v.push_back(serial::testing::CsvTestValue(index, k));
  return v;
}

std::string Bytes(const std::vector<std::uint8_t>& b) { return {b.begin(), b.end()}; }

TEST(SerialTactile, Framed16x16U16At1900HzFor10sLosesNothing) {
  if (kSanitized) GTEST_SKIP() << "a real-time rate test: run in the build without sanitizers";
  // The binary form a lab's own board sends: sync, u16 sequence, u32 device time,
  // 256 u16 samples, CRC-16: 524 bytes a frame, about 1 MB/s at 1.9 kHz.
  serial::SerialTactileParams p = Params16x16();
  p.protocol = "framed";
  p.framed_sequence = "u16";
  p.framed_timestamp = "u32";
  p.framed_crc = "crc16";
  Rig rig(p);
  ASSERT_TRUE(rig.WaitOpen()) << rig.stage.last_error();
  const serial::FramedLayout layout = serial::FramedLayoutOf(p);
  constexpr std::uint32_t kFrames = 19000;
  std::vector<DeviceWrite> writes;
  std::size_t bytes = 0;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    writes.push_back({Bytes(FramedEncode(layout, i & 0xFFFF, i * 526, Samples(i, 256)))});
    bytes += writes.back().bytes.size();
  }
  rig.device.StartStream(std::move(writes), 1900);
  rig.Collect(kFrames, 120);
  rig.device.JoinStream();
  const double seconds = rig.device.stream_seconds();
  std::printf("framed u16 16x16: %u frames, %.1f MB in %.2f s: %.2f MB/s\n", kFrames,
              static_cast<double>(bytes) * 1e-6, seconds,
              static_cast<double>(bytes) * 1e-6 / seconds);
  EXPECT_EQ(rig.Indices(), Iota(0, kFrames));
  EXPECT_EQ(rig.stage.queue_drops(), 0u);
  EXPECT_EQ(rig.stage.metrics().bad_inputs.Get(), 0u);
  EXPECT_EQ(rig.stage.lost_frames(), 0u);  // the u16 sequence wrapped without a gap
}

TEST(SerialTactile, FramedGapsInTheSequenceAreLostFramesAndBadCrcsAreCounted) {
  serial::SerialTactileParams p = Params16x16();
  p.protocol = "framed";
  p.framed_sequence = "u16";
  p.framed_crc = "crc32c";
  Rig rig(p);
  ASSERT_TRUE(rig.WaitOpen()) << rig.stage.last_error();
  const serial::FramedLayout layout = serial::FramedLayoutOf(p);
  std::vector<DeviceWrite> writes;
  std::vector<std::int64_t> expected;
  for (std::uint32_t i = 0; i < 300; ++i) {
    if (i % 50 == 7) continue;  // the device lost it: a gap in the sequence
    std::string frame = Bytes(FramedEncode(layout, i, 0, Samples(i, 256)));
    if (i % 50 == 20) {
      frame = FakeDevice::WithBitFlipped(frame, 100, 3);  // a bad CRC: counted, dropped
    } else {
      expected.push_back(i);
    }
    writes.push_back({frame});
  }
  rig.device.StartStream(std::move(writes), 2000);
  rig.Collect(expected.size());
  rig.device.JoinStream();
  EXPECT_EQ(rig.Indices(), expected);
  EXPECT_EQ(Counter(rig.stage, "bad_checksum"), 6u);
  // 6 frames never sent and 6 dropped for their CRC: 12 sequence numbers missing.
  EXPECT_EQ(rig.stage.lost_frames(), 12u);
}

TEST(SerialTactile, Dsacon32mSixMatricesBecomeSixSensors) {
  // The SDH-2's controller: six matrices (14×6 and 13×6 alternately) in one RLE frame;
  // the stage starts push mode on open and emits one TactileFrame per matrix.
  serial::SerialTactileParams p = Params16x16();
  p.protocol = "dsacon32m";
  p.dsacon_matrices = "14x6 13x6 14x6 13x6 14x6 13x6";
  p.sensor_id = 10;
  p.queue_capacity = 2048;  // every frame of the test fits: no dependence on speed
  Rig rig(p);
  ASSERT_TRUE(rig.WaitOpen()) << rig.stage.last_error();
  const std::string start = rig.device.ReadReceived(1000);
  std::string error;
  const auto command = serial::MakeFrameDecoder(p, error)->StartCommand();
  EXPECT_EQ(start, Bytes(command));  // push mode asked for
  const int sizes[6] = {84, 78, 84, 78, 84, 78};
  constexpr std::uint32_t kFrames = 200;
  std::vector<DeviceWrite> writes;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    std::vector<std::uint16_t> texels;
    for (int n : sizes) {
      for (int k = 0; k < n; ++k) {
        texels.push_back(static_cast<std::uint16_t>(serial::testing::CsvTestValue(i, k)));
      }
    }
    writes.push_back({Bytes(DsaconEncodeFrame(i * 33, true, texels))});
  }
  rig.device.StartStream(std::move(writes), 500);
  rig.Collect(6 * kFrames, 30);
  rig.device.JoinStream();
  ASSERT_EQ(rig.Indices().size(), 6u * kFrames);
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    for (int m = 0; m < 6; ++m) EXPECT_EQ(rig.Indices()[6 * i + m], i) << "frame " << i;
  }
  EXPECT_EQ(rig.last.payload.sensor_id, 15u);  // sensor_id + the last matrix
  EXPECT_EQ(rig.last.payload.rows, 13);
  EXPECT_EQ(rig.last.payload.cols, 6);
  EXPECT_EQ(rig.stage.metrics().bad_inputs.Get(), 0u);
}

}  // namespace binary
}  // namespace
}  // namespace vtp
