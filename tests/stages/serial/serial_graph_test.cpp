// graphs/serial_tactile.yaml as a user runs it, with its device pointed (an override, as
// `--set array.device=...`) at a fake 16×16 array on a pty: an untouched start for the
// tare and the noise estimate, then a press. Contacts come out of the ContactSink.

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/io/contact_sink.h"
#include "stages/serial/serial_tactile.h"
#include "tests/stages/serial/fake_device.h"

namespace vtp {
namespace {

using serial::testing::DeviceWrite;
using serial::testing::FakeDevice;

/// Frame `index` of a 16×16 array at 100 counts with ±3 counts of noise, pressed by a
/// 3×3 bump round taxel (8, 8) when `pressed`.
std::string ArrayLine(int index, bool pressed) {
  std::string line;
  for (int r = 0; r < 16; ++r) {
    for (int c = 0; c < 16; ++c) {
      int v = 100 + (index * 131 + (r * 16 + c) * 71) % 7 - 3;
      if (pressed && std::abs(r - 8) <= 1 && std::abs(c - 8) <= 1) {
        v += r == 8 && c == 8 ? 400 : 200;
      }
      line += std::to_string(v);
      line += r == 15 && c == 15 ? "\r\n" : ",";
    }
  }
  return line;
}

TEST(SerialGraph, ContactsFromAFakeDeviceThroughTheGraphFile) {
  FakeDevice device;
  std::unique_ptr<Graph> graph;
  try {
    graph = Graph::Load("graphs/serial_tactile.yaml", BuiltinCatalog(),
                        {"array.device=" + device.path()});
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  Executor executor(*graph, RunOptions{});
  executor.Start();
  const auto& array = *static_cast<const SerialTactile*>(graph->FindStage("array"));
  const auto& sink = *static_cast<const ContactSink*>(graph->FindStage("sink"));
  auto wait_until = [](auto done, double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!done() && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return done();
  };
  ASSERT_TRUE(wait_until([&] { return array.device_open(); }, 5)) << array.last_error();
  constexpr int kUntouched = 200, kPressed = 400;
  std::vector<DeviceWrite> writes;
  for (int i = 0; i < kUntouched + kPressed; ++i) writes.push_back({ArrayLine(i, i >= kUntouched)});
  device.StartStream(std::move(writes), 1900);
  device.JoinStream();
  const std::uint64_t want_sets = kUntouched + kPressed - 50;  // less the tare
  // While the graph runs, only the sink's atomic counters may be read (processed: one
  // call per contact set here); its own tallies after Join.
  EXPECT_TRUE(wait_until([&] { return sink.metrics().processed.Get() >= want_sets; }, 10));
  executor.RequestStop();
  executor.Join();
  ASSERT_FALSE(executor.failure()) << executor.failure()->message;
  EXPECT_EQ(array.frames_emitted(), static_cast<std::uint64_t>(kUntouched + kPressed));
  EXPECT_EQ(sink.contact_sets(), want_sets);
  EXPECT_GE(sink.sets_with_contact(), static_cast<std::uint64_t>(kPressed * 9 / 10));
  EXPECT_LE(sink.sets_with_contact(), static_cast<std::uint64_t>(kPressed));
  EXPECT_EQ(array.metrics().bad_inputs.Get(), 0u);
}

}  // namespace
}  // namespace vtp
