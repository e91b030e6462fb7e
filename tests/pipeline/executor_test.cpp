// Whole-graph tests of the executor (docs/runtime.md): ordering and losslessness under
// backpressure across thread groups and wait strategies, counted drops, latest inputs and
// cycles through them, shutdown, stage failures, run bounds and the simulated clock's
// reproducibility. Assertions are on counts, order and equality, never on wall-clock
// durations or rates. This test carries the "concurrency" label, so it also runs under TSan.

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/io/frame_sink.h"
#include "stages/sim/tactile_sim.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/test_stages.h"

namespace vtp {
namespace {

using testing::CollectSink;
using testing::CounterSource;
using testing::Pass;
using testing::SampleAndHold;
using testing::Tick;

#if defined(__SANITIZE_THREAD__)
constexpr std::int64_t kScale = 5;  // TSan is 5-15x slower: fewer messages, same coverage
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
constexpr std::int64_t kScale = 5;
#else
constexpr std::int64_t kScale = 1;
#endif
#else
constexpr std::int64_t kScale = 1;
#endif

constexpr std::int64_t kSecondNs = 1'000'000'000;
// Generous: a run that has not ended by then is hung, not slow.
constexpr std::int64_t kHangNs = 20 * kSecondNs;

// ---- stages for these tests only ------------------------------------------------------

/// A sink that holds its first message until the test opens the gate, so that the edge in
/// front of it overflows deterministically; then it keeps every value like CollectSink.
class GateSink final : public StageOf<GateSink> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "GateSink";
  static constexpr std::string_view kDoc = "waits for the test, then keeps every tick";
  explicit GateSink(const Params&) {}
  void Process() override {
    // Bounded, so that a broken test cannot hang the binary.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!open.load(std::memory_order_acquire) && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    Message<Tick> m;
    if (in.Read(m)) values.push_back(m.payload.value);
  }
  InputPort<Tick> in{*this, "in"};
  std::atomic<bool> open{false};
  std::vector<std::int64_t> values;
};

struct SlowSinkParams {
  std::int64_t sleep_us = 20;
  template <class V>
  void Visit(V& v) {
    v("sleep_us", sleep_us, "sleep per message").NonNegative();
  }
};

/// A consumer slower than a free-running source: sleeps on every message.
class SlowSink final : public StageOf<SlowSink> {
 public:
  using Params = SlowSinkParams;
  static constexpr std::string_view kKind = "SlowSink";
  static constexpr std::string_view kDoc = "sleeps on each tick, keeps every tick";
  explicit SlowSink(const Params& p) : p_(p) {}
  void Process() override {
    Message<Tick> m;
    if (!in.Read(m)) return;
    values.push_back(m.payload.value);
    std::this_thread::sleep_for(std::chrono::microseconds(p_.sleep_us));
  }
  InputPort<Tick> in{*this, "in"};
  std::vector<std::int64_t> values;

 private:
  Params p_;
};

struct TestSourceParams {
  double rate_hz = 1000;
  std::int64_t count = 0;
  std::int64_t sleep_at = -1;  // this frame's Process sleeps `sleep_ms`
  std::int64_t sleep_ms = 0;
  std::int64_t throw_at = -1;  // this frame's Process throws
  template <class V>
  void Visit(V& v) {
    v("rate_hz", rate_hz, "ticks per second; 0 free-runs").NonNegative();
    v("count", count, "end of stream after this many ticks; 0: never");
    v("sleep_at", sleep_at, "frame whose Process sleeps; -1: none");
    v("sleep_ms", sleep_ms, "how long it sleeps");
    v("throw_at", throw_at, "frame whose Process throws; -1: none");
  }
};

/// A CounterSource that can be late (sleep inside Process) or throw.
class TestSource final : public StageOf<TestSource> {
 public:
  using Params = TestSourceParams;
  static constexpr std::string_view kKind = "TestSource";
  static constexpr std::string_view kDoc = "counter that can be late or throw";
  explicit TestSource(const Params& p)
      : p_(p), period_ns_(p.rate_hz > 0 ? static_cast<std::int64_t>(1e9 / p.rate_hz) : 0) {}
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override {
    if (next_ == p_.throw_at)
      throw std::runtime_error("source broke at frame " + std::to_string(next_));
    if (next_ == p_.sleep_at) std::this_thread::sleep_for(std::chrono::milliseconds(p_.sleep_ms));
    out.Emit(Tick{next_++}, NowNs());
    if (p_.count > 0 && next_ >= p_.count) Finish();
  }
  OutputPort<Tick> out{*this, "out"};

 private:
  Params p_;
  std::int64_t period_ns_;
  std::int64_t next_ = 0;
};

/// A stage whose Start fails, as one opening a missing file would.
class BadStart final : public StageOf<BadStart> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "BadStart";
  static constexpr std::string_view kDoc = "Start throws ConfigError";
  explicit BadStart(const Params&) {}
  void Start() override { throw ConfigError("path", "path = missing.bin: cannot open"); }
  void Process() override {
    Message<Tick> m;
    in.Read(m);
  }
  InputPort<Tick> in{*this, "in"};
};

/// Emits `copies` messages per input: more than one Process call's worth of room.
struct BurstParams {
  std::int64_t copies = 3;
  template <class V>
  void Visit(V& v) {
    v("copies", copies, "messages emitted per input").AtLeast(1);
  }
};

class Burst final : public StageOf<Burst> {
 public:
  using Params = BurstParams;
  static constexpr std::string_view kKind = "Burst";
  static constexpr std::string_view kDoc = "emits copies * value + i for i < copies";
  explicit Burst(const Params& p) : p_(p) {}
  void Process() override {
    Message<Tick> m;
    if (!in.Read(m)) return;
    for (std::int64_t i = 0; i < p_.copies; ++i) {
      out.Emit(Tick{m.payload.value * p_.copies + i}, m.origin_ns);
    }
  }
  InputPort<Tick> in{*this, "in"};
  OutputPort<Tick> out{*this, "out"};

 private:
  Params p_;
};

/// A pass-through that sleeps on every message: a slow middle stage.
struct SlowPassParams {
  std::int64_t sleep_us = 1000;
  template <class V>
  void Visit(V& v) {
    v("sleep_us", sleep_us, "sleep per message").NonNegative();
  }
};

class SlowPass final : public StageOf<SlowPass> {
 public:
  using Params = SlowPassParams;
  static constexpr std::string_view kKind = "SlowPass";
  static constexpr std::string_view kDoc = "forwards ticks, sleeping on each";
  explicit SlowPass(const Params& p) : p_(p) {}
  void Process() override {
    Message<Tick> m;
    if (!in.Read(m)) return;
    std::this_thread::sleep_for(std::chrono::microseconds(p_.sleep_us));
    out.Emit(m.payload, m.origin_ns);
  }
  InputPort<Tick> in{*this, "in"};
  OutputPort<Tick> out{*this, "out"};

 private:
  Params p_;
};

/// A sink whose Stop fails, as a flush to a full disk would.
class BadStop final : public StageOf<BadStop> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "BadStop";
  static constexpr std::string_view kDoc = "Stop throws";
  explicit BadStop(const Params&) {}
  void Process() override {
    Message<Tick> m;
    in.Read(m);
  }
  void Stop() override { throw std::runtime_error("flush failed"); }
  InputPort<Tick> in{*this, "in"};
};

const Catalog& Kinds() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<CounterSource>();
    c.Add<Pass>();
    c.Add<CollectSink>();
    c.Add<SampleAndHold>();
    c.Add<GateSink>();
    c.Add<SlowSink>();
    c.Add<TestSource>();
    c.Add<BadStart>();
    c.Add<Burst>();
    c.Add<BadStop>();
    c.Add<SlowPass>();
    return c;
  }();
  return catalog;
}

// ---- helpers --------------------------------------------------------------------------

std::unique_ptr<Graph> Load(const std::string& yaml, const Catalog& catalog = Kinds()) {
  try {
    return Graph::FromText(yaml, "test.yaml", catalog);
  } catch (const GraphError& e) {
    ADD_FAILURE() << "graph does not load:\n" << e.what() << "\n--- graph:\n" << yaml;
    return nullptr;
  }
}

template <class S>
S& StageOf(const Graph& graph, std::string_view name) {
  Stage* stage = graph.FindStage(name);
  VTP_CHECK(stage != nullptr);
  return *static_cast<S*>(stage);
}

std::string Describe(const std::optional<StageFailure>& f) {
  return f ? "stage '" + f->stage + "': " + f->message : std::string("no failure");
}

/// Starts, waits for the end, joins. False (after a failure is recorded) on a hang.
bool RunToEnd(Executor& executor, std::int64_t timeout_ns = kHangNs) {
  executor.Start();
  if (!executor.WaitFor(timeout_ns)) {
    ADD_FAILURE() << "the run did not end within " << timeout_ns / kSecondNs << " s";
    executor.RequestStop();
    return false;
  }
  executor.Join();
  return true;
}

/// Polls `done` every millisecond up to `timeout_ns`; false on timeout.
template <class F>
bool PollUntil(F done, std::int64_t timeout_ns = kHangNs) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_ns);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

std::vector<std::int64_t> Iota(std::int64_t first, std::int64_t n) {
  std::vector<std::int64_t> v(static_cast<std::size_t>(n));
  std::iota(v.begin(), v.end(), first);
  return v;
}

bool StrictlyIncreasing(const std::vector<std::int64_t>& v) {
  return std::adjacent_find(v.begin(), v.end(), [](auto a, auto b) { return a >= b; }) == v.end();
}

const EdgeBase& EdgeNamed(const Graph& graph, const std::string& name) {
  for (const auto& e : graph.edges()) {
    if (e->name() == name) return *e;
  }
  ADD_FAILURE() << "no edge " << name;
  VTP_CHECK(false);
  return *graph.edges().front();
}

/// Every edge: nothing lost silently. What entered the ring left it (popped or evicted) or
/// is still there; what did not enter was counted as dropped_newest.
void ExpectEdgesAccountedFor(const Graph& graph) {
  for (const auto& e : graph.edges()) {
    const EdgeMetrics& m = e->metrics();
    EXPECT_EQ(m.pushed.Get(), m.popped.Get() + m.dropped_oldest.Get() + e->SizeApprox())
        << e->name();
    if (e->overflow() == Overflow::kBlock) {
      EXPECT_EQ(m.dropped_oldest.Get(), 0u) << e->name();
      EXPECT_EQ(m.dropped_newest.Get(), 0u) << e->name();
    }
  }
}

// ---- simulated clock: reproducible ----------------------------------------------------

std::string TactileGraph(std::int64_t seed, double rate_hz = 1000) {
  std::ostringstream g;
  g << "name: tactile\n"
       "clock: simulated\n"
       "groups: {sensors: {wait: spin_then_park}, sinks: {wait: park}}\n"
       "stages:\n"
       "  left_array:\n"
       "    kind: TactileSim\n"
       "    group: sensors\n"
       "    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: "
    << rate_hz << ", seed: " << seed
    << "}\n"
       "  left_sink:\n"
       "    kind: FrameSink\n"
       "    group: sinks\n"
       "connections:\n"
       "  - {from: left_array.frames, to: left_sink.frames, capacity: 4, overflow: block}\n";
  return g.str();
}

struct SimResult {
  std::uint64_t checksum = 0;
  std::uint64_t received = 0;
  std::uint64_t emitted = 0;
  std::uint64_t late = 0;
};

SimResult RunTactile(std::int64_t seed, RunOptions options, double rate_hz = 1000) {
  std::unique_ptr<Graph> graph = Load(TactileGraph(seed, rate_hz), BuiltinCatalog());
  if (!graph) return {};
  Executor executor(*graph, options);
  RunToEnd(executor);
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  const auto& sink = StageOf<FrameSink>(*graph, "left_sink");
  const Stage& source = *graph->FindStage("left_array");
  return {sink.checksum(), sink.received(), source.metrics().processed.Get(),
          source.metrics().late_frames.Get()};
}

TEST(SimulatedClock, SameSeedSameFramesBitForBit) {
  const SimResult a = RunTactile(7, RunOptions{0, 500, false, 32});
  const SimResult b = RunTactile(7, RunOptions{0, 500, false, 32});
  EXPECT_EQ(a.received, 500u);
  EXPECT_EQ(b.received, 500u);
  EXPECT_EQ(a.checksum, b.checksum);
  // The batch size changes how work is interleaved, not what comes out.
  const SimResult c = RunTactile(7, RunOptions{0, 500, false, 1});
  EXPECT_EQ(c.received, 500u);
  EXPECT_EQ(c.checksum, a.checksum);
}

TEST(SimulatedClock, SameSeedSameFramesWithDuration) {
  const SimResult a = RunTactile(3, RunOptions{0.25, 0, false, 32});
  const SimResult b = RunTactile(3, RunOptions{0.25, 0, false, 32});
  EXPECT_EQ(a.received, 250u);
  EXPECT_EQ(a.received, b.received);
  EXPECT_EQ(a.checksum, b.checksum);
}

TEST(SimulatedClock, DifferentSeedDifferentFrames) {
  const SimResult a = RunTactile(7, RunOptions{0, 500, false, 32});
  const SimResult b = RunTactile(8, RunOptions{0, 500, false, 32});
  EXPECT_EQ(a.received, b.received);
  EXPECT_NE(a.checksum, b.checksum);
}

// ---- every value once, in order, under backpressure ------------------------------------

struct Layout {
  const char* name;
  const char* groups;    // the `groups:` map
  const char* where[4];  // groups of src, p1, p2, sink
  int capacity;
  int batch;
  std::int64_t messages;  // free-running: more threads than cores makes each hand-off slow
};

const Layout kLayouts[] = {
    {"OneGroup", "{main: {wait: spin_then_park}}", {"main", "main", "main", "main"}, 4, 32, 5000},
    {"OneGroupBatch1", "{main: {wait: park}}", {"main", "main", "main", "main"}, 2, 1, 5000},
    {"TwoGroups",
     "{a: {wait: spin_then_park}, b: {wait: park}}",
     {"a", "a", "b", "b"},
     4,
     32,
     5000},
    {"ThreeGroupsSpinParkSpinThenPark",
     "{a: {wait: spin}, b: {wait: park}, c: {wait: spin_then_park}}",
     {"a", "b", "c", "c"},
     4,
     32,
     2000},
    {"FourGroupsBatch1",
     "{a: {wait: spin_then_park}, b: {wait: park}, c: {wait: spin}, d: {wait: park}}",
     {"a", "b", "c", "d"},
     2,
     1,
     1000},
    {"SinkAlone", "{a: {wait: park}, b: {wait: spin_then_park}}", {"a", "a", "a", "b"}, 4, 8, 5000},
    // Capacity 64: a producer that found a cross-group edge full waits for 4 free slots
    // (kResumeRoomShare), and the consumer wakes it only then.
    {"TwoGroupsResumeRoom",
     "{a: {wait: park}, b: {wait: spin_then_park}}",
     {"a", "a", "b", "b"},
     64,
     32,
     20000},
    {"TwoGroupsResumeRoomParkedSink",
     "{a: {wait: spin_then_park}, b: {wait: park}}",
     {"a", "a", "a", "b"},
     64,
     1,
     5000},
    // `poll` groups sleep when idle and are never woken: every value still arrives.
    {"PollingGroups", "{a: {wait: poll}, b: {wait: poll}}", {"a", "a", "b", "b"}, 4, 32, 2000},
};

std::string ChainGraph(const Layout& l, const char* clock, double rate_hz, std::int64_t count,
                       std::int64_t start) {
  std::ostringstream g;
  g << "name: chain\nclock: " << clock << "\ngroups: " << l.groups << "\nstages:\n"
    << "  src: {kind: CounterSource, group: " << l.where[0] << ", params: {rate_hz: " << rate_hz
    << ", count: " << count << ", start: " << start << "}}\n"
    << "  p1: {kind: Pass, group: " << l.where[1] << ", params: {add: 1}}\n"
    << "  p2: {kind: Pass, group: " << l.where[2] << ", params: {add: 10}}\n"
    << "  sink: {kind: CollectSink, group: " << l.where[3] << "}\n"
    << "connections:\n";
  for (const char* edge :
       {"{from: src.out, to: p1.in", "{from: p1.out, to: p2.in", "{from: p2.out, to: sink.in"}) {
    g << "  - " << edge << ", capacity: " << l.capacity << ", overflow: block}\n";
  }
  return g.str();
}

class ChainTest : public ::testing::TestWithParam<Layout> {};

TEST_P(ChainTest, FreeRunEveryValueOnceInOrder) {
  const Layout& l = GetParam();
  // Small rings, batch 1 and more threads than cores make every hand-off a wake-up or a
  // context switch: a few thousand messages exercise backpressure plenty.
  const std::int64_t n = l.messages / kScale;
  std::unique_ptr<Graph> graph = Load(ChainGraph(l, "realtime", 0, n, 5));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, l.batch});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  const auto& sink = StageOf<CollectSink>(*graph, "sink");
  ASSERT_EQ(sink.values.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(sink.values, Iota(5 + 11, n));
  for (const auto& e : graph->edges()) {
    EXPECT_EQ(e->metrics().pushed.Get(), static_cast<std::uint64_t>(n)) << e->name();
    EXPECT_EQ(e->metrics().popped.Get(), static_cast<std::uint64_t>(n)) << e->name();
    EXPECT_LE(e->metrics().depth_high_water.Get(), static_cast<std::uint64_t>(l.capacity))
        << e->name();
  }
  ExpectEdgesAccountedFor(*graph);
}

TEST_P(ChainTest, PacedEveryValueOnceInOrder) {
  const Layout& l = GetParam();
  const std::int64_t n = 100;
  std::unique_ptr<Graph> graph = Load(ChainGraph(l, "realtime", 2000, n, 0));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, false, l.batch});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(11, n));
  ExpectEdgesAccountedFor(*graph);
}

TEST_P(ChainTest, SimulatedEveryValueOnceInOrder) {
  const Layout& l = GetParam();
  const std::int64_t n = 5000;
  std::unique_ptr<Graph> graph = Load(ChainGraph(l, "simulated", 1000, n, 3));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, false, l.batch});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(3 + 11, n));
  // Simulated time: the last frame was at (n - 1) periods; the executor may step to the
  // next deadline to find the source finished, but no further.
  EXPECT_GE(executor.ElapsedNs(), (n - 1) * 1'000'000);
  EXPECT_LE(executor.ElapsedNs(), n * 1'000'000);
  ExpectEdgesAccountedFor(*graph);
}

INSTANTIATE_TEST_SUITE_P(Layouts, ChainTest, ::testing::ValuesIn(kLayouts),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Executor, FanOutEachConsumerGetsEveryValue) {
  const std::int64_t n = 4000 / kScale;
  std::unique_ptr<Graph> graph = Load(
      "name: fan_out\n"
      "groups: {a: {wait: spin_then_park}, b: {wait: park}, c: {wait: spin_then_park}}\n"
      "stages:\n"
      "  src: {kind: CounterSource, group: a, params: {rate_hz: 0, count: " +
      std::to_string(n) +
      "}}\n"
      "  near: {kind: CollectSink, group: a}\n"
      "  far: {kind: CollectSink, group: b}\n"
      "  farther: {kind: Pass, group: c, params: {add: 1}}\n"
      "  farthest: {kind: CollectSink, group: b}\n"
      "connections:\n"
      "  - {from: src.out, to: near.in, capacity: 4, overflow: block}\n"
      "  - {from: src.out, to: far.in, capacity: 2, overflow: block}\n"
      "  - {from: src.out, to: farther.in, capacity: 8, overflow: block}\n"
      "  - {from: farther.out, to: farthest.in, capacity: 2, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  EXPECT_EQ(StageOf<CollectSink>(*graph, "near").values, Iota(0, n));
  EXPECT_EQ(StageOf<CollectSink>(*graph, "far").values, Iota(0, n));
  EXPECT_EQ(StageOf<CollectSink>(*graph, "farthest").values, Iota(1, n));
  ExpectEdgesAccountedFor(*graph);
}

// A source fed by a thread of its own asks for a Process call (RequestProcess) instead of
// waiting for its next deadline, 10 s away here: each request is served while the group
// parks (or spins before parking), and the period's phase is kept (no late frames).
class RequestedProcess : public ::testing::TestWithParam<std::string> {};

TEST_P(RequestedProcess, RunsTheSourceAheadOfItsDeadlineAndKeepsItsPhase) {
  std::unique_ptr<Graph> graph = Load(
      "name: requested\n"
      "clock: realtime\n"
      "groups: {g: {wait: " +
      GetParam() +
      "}}\n"
      "stages:\n"
      "  source: {kind: TestSource, group: g, params: {rate_hz: 0.1}}\n"
      "  sink: {kind: CollectSink, group: g}\n"
      "connections:\n"
      "  - {from: source.out, to: sink.in, capacity: 16, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  executor.Start();
  Stage& source = *graph->FindStage("source");
  const Stage& sink = *graph->FindStage("sink");
  // The first call is at the start; each request then brings one more, and the sink
  // reads it. Without the request the next would come 10 s later.
  ASSERT_TRUE(PollUntil([&] { return sink.metrics().processed.Get() >= 1; }, 5 * kSecondNs));
  for (std::uint64_t k = 2; k <= 6; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // let the group park
    source.RequestProcess();
    EXPECT_TRUE(PollUntil([&] { return source.metrics().processed.Get() >= k; }, 5 * kSecondNs))
        << "request " << k - 1 << " not served";
  }
  executor.RequestStop();
  executor.Join();
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  EXPECT_EQ(source.metrics().late_frames.Get(), 0u);
  EXPECT_FALSE(source.process_requested());
}

INSTANTIATE_TEST_SUITE_P(WaitStrategies, RequestedProcess,
                         ::testing::Values("park", "spin_then_park"));

TEST(Executor, MoreSpinningGroupsThanCoresAreDemotedWithANote) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  if (cores > 8) GTEST_SKIP() << cores << " cores: too many threads for this test";
  // cores + 1 spinning groups, one Pass each.
  const unsigned groups = cores + 1;
  std::ostringstream g;
  g << "name: spinners\ngroups: {";
  for (unsigned i = 0; i < groups; ++i) g << (i ? ", " : "") << "g" << i << ": {wait: spin}";
  g << "}\nstages:\n  src: {kind: CounterSource, group: g0, params: {rate_hz: 0, count: 200}}\n";
  for (unsigned i = 1; i < groups; ++i) g << "  p" << i << ": {kind: Pass, group: g" << i << "}\n";
  g << "  sink: {kind: CollectSink, group: g0}\nconnections:\n";
  std::string from = "src";
  for (unsigned i = 1; i < groups; ++i) {
    g << "  - {from: " << from << ".out, to: p" << i << ".in, capacity: 4}\n";
    from = "p" + std::to_string(i);
  }
  g << "  - {from: " << from << ".out, to: sink.in, capacity: 4}\n";
  std::unique_ptr<Graph> graph = Load(g.str());
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  ASSERT_EQ(executor.notes().size(), 1u);
  EXPECT_NE(executor.notes()[0].find("spin_then_park"), std::string::npos) << executor.notes()[0];
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(0, 200));
}

// ---- drops are counted, never silent ---------------------------------------------------

std::string DropGraph(const char* sink_kind, const char* overflow, std::int64_t count, int capacity,
                      const char* sink_params = "{}") {
  // `rate_hz: 0,` is the free-running source; DropTest replaces it to pace the source.
  return std::string(
             "name: drops\n"
             "groups: {fast: {wait: spin_then_park}, slow: {wait: park}}\n"
             "stages:\n"
             "  src: {kind: CounterSource, group: fast, params: {rate_hz: 0, count: ") +
         std::to_string(count) +
         "}}\n"
         "  sink: {kind: " +
         sink_kind + ", group: slow, params: " + sink_params +
         "}\n"
         "connections:\n"
         "  - {from: src.out, to: sink.in, capacity: " +
         std::to_string(capacity) + ", overflow: " + overflow + "}\n";
}

/// Runs the gated graph: the sink holds its first message until the source has offered
/// everything (a dropping edge) or filled the ring (a blocking edge).
std::unique_ptr<Graph> RunGated(const char* overflow, std::int64_t n, int capacity) {
  std::unique_ptr<Graph> graph = Load(DropGraph("GateSink", overflow, n, capacity));
  if (!graph) return nullptr;
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  executor.Start();
  const Stage& src = *graph->FindStage("src");
  const EdgeBase& edge = *graph->edges()[0];
  const bool blocks = edge.overflow() == Overflow::kBlock;
  EXPECT_TRUE(PollUntil([&] {
    return blocks ? edge.metrics().pushed.Get() >= static_cast<std::uint64_t>(capacity)
                  : src.end_of_stream();
  })) << "the source did not get that far";
  StageOf<GateSink>(*graph, "sink").open.store(true, std::memory_order_release);
  EXPECT_TRUE(executor.WaitFor(kHangNs));
  executor.Join();
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  return graph;
}

TEST(Drops, DropNewestKeepsTheFirstAndCountsTheRest) {
  const std::int64_t n = 100;
  std::unique_ptr<Graph> graph = RunGated("drop_newest", n, 2);
  ASSERT_TRUE(graph);
  const EdgeMetrics& m = graph->edges()[0]->metrics();
  // The ring filled with 0 and 1 while the sink held; everything after was refused.
  EXPECT_EQ(StageOf<GateSink>(*graph, "sink").values, (std::vector<std::int64_t>{0, 1}));
  EXPECT_EQ(m.pushed.Get(), 2u);
  EXPECT_EQ(m.popped.Get(), 2u);
  EXPECT_EQ(m.dropped_newest.Get(), static_cast<std::uint64_t>(n - 2));
  EXPECT_EQ(m.dropped_oldest.Get(), 0u);
  EXPECT_EQ(m.pushed.Get() + m.dropped_newest.Get(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(m.depth_high_water.Get(), 2u);
}

TEST(Drops, DropOldestKeepsTheNewestAndCountsTheRest) {
  const std::int64_t n = 100;
  std::unique_ptr<Graph> graph = RunGated("drop_oldest", n, 2);
  ASSERT_TRUE(graph);
  const EdgeMetrics& m = graph->edges()[0]->metrics();
  EXPECT_EQ(StageOf<GateSink>(*graph, "sink").values, (std::vector<std::int64_t>{n - 2, n - 1}));
  EXPECT_EQ(m.pushed.Get(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(m.popped.Get(), 2u);
  EXPECT_EQ(m.dropped_oldest.Get(), static_cast<std::uint64_t>(n - 2));
  EXPECT_EQ(m.dropped_newest.Get(), 0u);
  EXPECT_EQ(m.pushed.Get(), m.popped.Get() + m.dropped_oldest.Get());
}

TEST(Drops, BlockLosesNothingBehindAGate) {
  const std::int64_t n = 100;
  std::unique_ptr<Graph> graph = RunGated("block", n, 2);
  ASSERT_TRUE(graph);
  EXPECT_EQ(StageOf<GateSink>(*graph, "sink").values, Iota(0, n));
  EXPECT_EQ(graph->edges()[0]->metrics().depth_high_water.Get(), 2u);
  ExpectEdgesAccountedFor(*graph);
}

struct DropCase {
  const char* name;
  const char* overflow;
  const char* sink;  // SlowSink or CollectSink
  const char* sink_params;
  double rate_hz;  // 0: free-run
  int capacity;
};

const DropCase kDropCases[] = {
    // A sleeping consumer behind a free-running source: almost everything is dropped.
    {"DropOldestSlowSink", "drop_oldest", "SlowSink", "{sleep_us: 20}", 0, 4},
    {"DropNewestSlowSink", "drop_newest", "SlowSink", "{sleep_us: 20}", 0, 4},
    // A paced source about as fast as the consumer: a mix of drops and deliveries.
    {"DropOldestMixed", "drop_oldest", "SlowSink", "{sleep_us: 50}", 20000, 2},
    {"DropNewestMixed", "drop_newest", "SlowSink", "{sleep_us: 50}", 20000, 2},
    // A fast consumer racing the evicting producer on a tiny ring.
    {"DropOldestRace", "drop_oldest", "CollectSink", "{}", 0, 2},
    {"DropNewestRace", "drop_newest", "CollectSink", "{}", 0, 2},
};

class DropTest : public ::testing::TestWithParam<DropCase> {};

TEST_P(DropTest, EveryLossCountedAndOrderKept) {
  const DropCase& c = GetParam();
  const std::string overflow = c.overflow;
  const std::int64_t n = (c.rate_hz > 0 ? 1000 : 20'000) / kScale;
  std::string yaml = DropGraph(c.sink, c.overflow, n, c.capacity, c.sink_params);
  if (c.rate_hz > 0) {
    const std::string free = "rate_hz: 0,";
    yaml.replace(yaml.find(free), free.size(), "rate_hz: " + std::to_string(c.rate_hz) + ",");
  }
  std::unique_ptr<Graph> graph = Load(yaml);
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, false, 32});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  const std::vector<std::int64_t>& values = std::string(c.sink) == "SlowSink"
                                                ? StageOf<SlowSink>(*graph, "sink").values
                                                : StageOf<CollectSink>(*graph, "sink").values;
  const EdgeMetrics& m = graph->edges()[0]->metrics();
  ASSERT_FALSE(values.empty());
  EXPECT_TRUE(StrictlyIncreasing(values)) << "reordered or duplicated";
  EXPECT_EQ(values.size(), m.popped.Get());
  EXPECT_EQ(graph->edges()[0]->SizeApprox(), 0u);  // drained
  // Offered = accepted + refused; accepted = consumed + evicted.
  EXPECT_EQ(m.pushed.Get() + m.dropped_newest.Get(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(m.pushed.Get(), m.popped.Get() + m.dropped_oldest.Get());
  EXPECT_EQ(values.size() + m.dropped_oldest.Get() + m.dropped_newest.Get(),
            static_cast<std::uint64_t>(n));
  EXPECT_LE(m.depth_high_water.Get(), static_cast<std::uint64_t>(c.capacity));
  if (overflow == "drop_oldest") {
    EXPECT_EQ(m.dropped_newest.Get(), 0u);
    EXPECT_EQ(values.back(), n - 1);  // the newest is never evicted
  } else {
    EXPECT_EQ(m.dropped_oldest.Get(), 0u);
    EXPECT_EQ(values.front(), 0);  // the first push always finds room
  }
  // Not asserted: how much was dropped (it depends on the machine). Reported instead.
  std::printf("[   INFO   ] %s: %zu of %lld consumed, %llu dropped\n", c.name, values.size(),
              static_cast<long long>(n),
              static_cast<unsigned long long>(m.dropped_oldest.Get() + m.dropped_newest.Get()));
}

INSTANTIATE_TEST_SUITE_P(Policies, DropTest, ::testing::ValuesIn(kDropCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Drops, BurstIntoACrossGroupBlockingEdgeWaitsForRoom) {
  // Burst emits 3 messages per Process into a ring of 2 owned by a slower group: the
  // producer waits for room inside Push, and nothing is lost.
  const std::int64_t n = 300 / kScale;
  std::unique_ptr<Graph> graph = Load(
      "name: burst\n"
      "groups: {a: {wait: spin_then_park}, b: {wait: park}}\n"
      "stages:\n"
      "  src: {kind: CounterSource, group: a, params: {rate_hz: 0, count: " +
      std::to_string(n) +
      "}}\n"
      "  burst: {kind: Burst, group: a, params: {copies: 3}}\n"
      "  sink: {kind: SlowSink, group: b, params: {sleep_us: 10}}\n"
      "connections:\n"
      "  - {from: src.out, to: burst.in, capacity: 2, overflow: block}\n"
      "  - {from: burst.out, to: sink.in, capacity: 2, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  EXPECT_EQ(StageOf<SlowSink>(*graph, "sink").values, Iota(0, 3 * n));
  ExpectEdgesAccountedFor(*graph);
}

TEST(Drops, FailureReleasesAProducerWaitingForRoom) {
  // Burst waits for room on a full cross-group edge when the consumer throws: the wait
  // ends, and what it could not push is counted, not lost silently.
  std::unique_ptr<Graph> graph = Load(
      "name: burst_fail\n"
      "groups: {a: {wait: spin_then_park}, b: {wait: park}}\n"
      "stages:\n"
      "  src: {kind: CounterSource, group: a, params: {rate_hz: 0}}\n"
      "  burst: {kind: Burst, group: a, params: {copies: 8}}\n"
      "  p: {kind: Pass, group: b, params: {throw_at: 20}}\n"
      "  sink: {kind: CollectSink, group: b}\n"
      "connections:\n"
      "  - {from: src.out, to: burst.in, capacity: 2, overflow: block}\n"
      "  - {from: burst.out, to: p.in, capacity: 2, overflow: block}\n"
      "  - {from: p.out, to: sink.in, capacity: 4, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(kHangNs)) << "the producer stayed blocked after the failure";
  executor.Join();
  ASSERT_TRUE(executor.failure());
  EXPECT_EQ(executor.failure()->stage, "p");
  const std::vector<std::int64_t>& values = StageOf<CollectSink>(*graph, "sink").values;
  EXPECT_EQ(values, Iota(0, static_cast<std::int64_t>(values.size())));
  EXPECT_LE(values.size(), 20u);
  const EdgeBase& edge = EdgeNamed(*graph, "burst.out->p.in");
  EXPECT_EQ(edge.metrics().pushed.Get(), edge.metrics().popped.Get() + edge.SizeApprox());
  EXPECT_EQ(edge.metrics().dropped_oldest.Get(), 0u);
}

// ---- a simulated run must not hang -----------------------------------------------------

constexpr const char* kChildEnv = "VTP_EXECUTOR_TEST_CHILD";

/// Runs this test binary again with only `test` selected and kChildEnv set, so that a
/// hang can be detected and killed without hanging this process. Returns the wait status,
/// or nullopt when the child had to be killed after `timeout_ns`.
std::optional<int> RunInChild(const std::string& test, std::int64_t timeout_ns) {
  const std::string filter = "--gtest_filter=" + test;
  char* const argv[] = {const_cast<char*>("executor_test"), const_cast<char*>(filter.c_str()),
                        nullptr};
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) env_strings.emplace_back(*e);
  env_strings.push_back(std::string(kChildEnv) + "=1");
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv, envp.data()) != 0) {
    ADD_FAILURE() << "cannot spawn /proc/self/exe";
    return std::nullopt;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_ns);
  for (;;) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    if (std::chrono::steady_clock::now() >= until) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return std::nullopt;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

TEST(SimulatedClockChild, BurstIntoAFullCrossGroupBlockingEdge) {
  if (std::getenv(kChildEnv) == nullptr) {
    GTEST_SKIP()
        << "run in a child process by SimulatedClock.BurstIntoAFullBlockingEdgeDoesNotHang";
  }
  // Groups mean nothing under the simulated clock: everything runs on one thread, so a
  // consumer cannot make room while Burst is inside Process.
  std::unique_ptr<Graph> graph = Load(
      "name: burst\n"
      "clock: simulated\n"
      "groups: {a: {wait: park}, b: {wait: park}}\n"
      "stages:\n"
      "  src: {kind: CounterSource, group: a, params: {rate_hz: 1000, count: 10}}\n"
      "  burst: {kind: Burst, group: a, params: {copies: 3}}\n"
      "  sink: {kind: CollectSink, group: b}\n"
      "connections:\n"
      "  - {from: src.out, to: burst.in, capacity: 2, overflow: block}\n"
      "  - {from: burst.out, to: sink.in, capacity: 2, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  executor.Start();
  if (!executor.WaitFor(3 * kSecondNs)) {  // 10 simulated frames take microseconds
    std::printf("the simulated run hung\n");
    std::fflush(stdout);
    std::_Exit(3);  // the executor thread cannot be joined
  }
  executor.Join();
  // Either the stage fails with its name (the graph cannot make progress), or every
  // value arrives.
  if (executor.failure()) {
    EXPECT_EQ(executor.failure()->stage, "burst") << Describe(executor.failure());
  } else {
    EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(0, 30));
  }
}

TEST(SimulatedClock, BurstIntoAFullBlockingEdgeDoesNotHang) {
  // A stage that emits more than its blocking edge can hold, in a simulated graph whose
  // stages name different groups. Acceptable: a StageFailure naming it, or the always-on
  // check's abort (as for a same-group edge in realtime). Not acceptable: a hang.
  const std::optional<int> status =
      RunInChild("SimulatedClockChild.BurstIntoAFullCrossGroupBlockingEdge", kHangNs);
  ASSERT_TRUE(status) << "the child did not end at all (killed after " << kHangNs / kSecondNs
                      << " s)";
  const bool exited_ok = WIFEXITED(*status) && WEXITSTATUS(*status) == 0;
  const bool aborted = WIFSIGNALED(*status) && WTERMSIG(*status) == SIGABRT;
  EXPECT_TRUE(exited_ok || aborted)
      << (WIFEXITED(*status) && WEXITSTATUS(*status) == 3
              ? "the simulated run hung: Burst waits for room forever inside Push"
              : "the child failed, status " + std::to_string(*status));
}

// ---- latest inputs ---------------------------------------------------------------------

TEST(LatestInput, SampleAndHoldSeesTheNewestSlowValue) {
  // fast: 1000 Hz, values 0..19. slow: 300 Hz (period 3'333'333 ns), values 1000..1003.
  // Ties in time go in topological order (fast first, it comes first in the file), so a
  // fast frame at t sees the slow frames emitted strictly before t.
  std::unique_ptr<Graph> graph = Load(
      "name: sample_and_hold\n"
      "clock: simulated\n"
      "stages:\n"
      "  fast: {kind: CounterSource, params: {rate_hz: 1000, count: 20}}\n"
      "  slow: {kind: CounterSource, params: {rate_hz: 300, count: 4, start: 1000}}\n"
      "  sah: {kind: SampleAndHold}\n"
      "  sink: {kind: CollectSink}\n"
      "connections:\n"
      "  - {from: fast.out, to: sah.fast, capacity: 4, overflow: block}\n"
      "  - {from: slow.out, to: sah.slow, capacity: 2}\n"
      "  - {from: sah.out, to: sink.in, capacity: 4, overflow: block}\n");
  ASSERT_TRUE(graph);
  const std::int64_t fast_period = graph->FindStage("fast")->period_ns();
  const std::int64_t slow_period = graph->FindStage("slow")->period_ns();
  ASSERT_EQ(fast_period, 1'000'000);
  ASSERT_EQ(slow_period, 3'333'333);
  Executor executor(*graph, RunOptions{});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  std::vector<std::int64_t> expected;
  for (std::int64_t k = 0; k < 20; ++k) {
    std::int64_t held = 0;
    for (std::int64_t j = 0; j < 4; ++j) {
      if (j * slow_period < k * fast_period) held = 1000 + j;
    }
    expected.push_back(k + held);
  }
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, expected);
  EXPECT_EQ(EdgeNamed(*graph, "slow.out->sah.slow").overflow(), Overflow::kDropOldest)
      << "a latest input's default overflow";
}

std::string CycleGraph(const char* clock, std::int64_t n) {
  return std::string("name: cycle\nclock: ") + clock +
         "\n"
         "groups: {a: {wait: spin_then_park}, b: {wait: park}}\n"
         "stages:\n"
         "  src: {kind: CounterSource, group: a, params: {rate_hz: 1000, count: " +
         std::to_string(n) +
         "}}\n"
         "  sah: {kind: SampleAndHold, group: a}\n"
         "  feedback: {kind: Pass, group: b}\n"
         "  sink: {kind: CollectSink, group: b}\n"
         "connections:\n"
         "  - {from: src.out, to: sah.fast, capacity: 4, overflow: block}\n"
         "  - {from: sah.out, to: feedback.in, capacity: 4, overflow: block}\n"
         "  - {from: sah.out, to: sink.in, capacity: 4, overflow: block}\n"
         "  - {from: feedback.out, to: sah.slow, capacity: 2}\n";
}

TEST(LatestInput, CycleThroughALatestInputTerminatesSimulated) {
  // out_k = k + out_{k-1} (the feedback of the previous output is always in before the next
  // fast frame under lockstep), out_0 = 0: the triangular numbers.
  const std::int64_t n = 200;
  std::unique_ptr<Graph> graph = Load(CycleGraph("simulated", n));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  std::vector<std::int64_t> expected;
  for (std::int64_t k = 0; k < n; ++k) expected.push_back(k * (k + 1) / 2);
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, expected);
  ExpectEdgesAccountedFor(*graph);
}

TEST(LatestInput, CycleThroughALatestInputTerminatesRealtime) {
  const std::int64_t n = 5000 / kScale;
  std::unique_ptr<Graph> graph = Load(CycleGraph("realtime", n));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  const std::vector<std::int64_t>& values = StageOf<CollectSink>(*graph, "sink").values;
  ASSERT_EQ(values.size(), static_cast<std::size_t>(n));
  // Timing decides which feedback is held, but it is some earlier output (or none), and
  // outputs only grow: k <= out_k <= k(k+1)/2, strictly increasing.
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t v = values[static_cast<std::size_t>(k)];
    ASSERT_GE(v, k) << k;
    ASSERT_LE(v, k * (k + 1) / 2) << k;
  }
  EXPECT_TRUE(StrictlyIncreasing(values));
  ExpectEdgesAccountedFor(*graph);
}

// ---- shutdown ---------------------------------------------------------------------------

std::string EndlessGraph(const char* clock) {
  return std::string("name: endless\nclock: ") + clock +
         "\n"
         "groups: {a: {wait: spin_then_park}, b: {wait: park}, c: {wait: spin_then_park}}\n"
         "stages:\n"
         "  src: {kind: CounterSource, group: a, params: {rate_hz: 1000, count: 0}}\n"
         "  p: {kind: Pass, group: b}\n"
         "  sink: {kind: CollectSink, group: c}\n"
         "connections:\n"
         "  - {from: src.out, to: p.in, capacity: 4, overflow: block}\n"
         "  - {from: p.out, to: sink.in, capacity: 4, overflow: block}\n";
}

void ExpectStopsAndDrains(const char* clock) {
  std::unique_ptr<Graph> graph = Load(EndlessGraph(clock));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  executor.Start();
  const Stage& sink = *graph->FindStage("sink");
  ASSERT_TRUE(PollUntil([&] { return sink.metrics().processed.Get() >= 20; }));
  EXPECT_FALSE(executor.finished());
  executor.RequestStop();
  ASSERT_TRUE(executor.WaitFor(2 * kSecondNs)) << "RequestStop did not end the threads";
  executor.Join();
  executor.Join();  // idempotent
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  const std::uint64_t emitted = graph->FindStage("src")->metrics().processed.Get();
  for (const auto& e : graph->edges()) {
    EXPECT_EQ(e->metrics().pushed.Get(), emitted) << e->name();
    EXPECT_EQ(e->metrics().popped.Get(), emitted) << e->name() << ": not drained";
    EXPECT_EQ(e->SizeApprox(), 0u) << e->name();
  }
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values,
            Iota(0, static_cast<std::int64_t>(emitted)));
}

TEST(Shutdown, RequestStopEndsAnEndlessRealtimeGraphAndDrains) { ExpectStopsAndDrains("realtime"); }

TEST(Shutdown, RequestStopEndsAnEndlessSimulatedGraphAndDrains) {
  ExpectStopsAndDrains("simulated");
}

TEST(Shutdown, RequestStopWhileTheSinkIsBehind) {
  // The sink is slower than the source, so the block edges are full when the stop comes.
  std::unique_ptr<Graph> graph = Load(
      "name: behind\n"
      "groups: {a: {wait: spin_then_park}, b: {wait: park}}\n"
      "stages:\n"
      "  src: {kind: CounterSource, group: a, params: {rate_hz: 0}}\n"
      "  p: {kind: Pass, group: a}\n"
      "  sink: {kind: SlowSink, group: b, params: {sleep_us: 200}}\n"
      "connections:\n"
      "  - {from: src.out, to: p.in, capacity: 4, overflow: block}\n"
      "  - {from: p.out, to: sink.in, capacity: 8, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  executor.Start();
  const Stage& sink = *graph->FindStage("sink");
  ASSERT_TRUE(PollUntil([&] { return sink.metrics().processed.Get() >= 20; }));
  executor.RequestStop();
  ASSERT_TRUE(executor.WaitFor(2 * kSecondNs)) << "RequestStop did not end the threads";
  executor.Join();
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  const auto emitted =
      static_cast<std::int64_t>(graph->FindStage("src")->metrics().processed.Get());
  EXPECT_EQ(StageOf<SlowSink>(*graph, "sink").values, Iota(0, emitted));
  ExpectEdgesAccountedFor(*graph);
}

double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

TEST(Shutdown, DrainAfterStopParksIdleGroups) {
  // After RequestStop the graph drains a full queue through a slow stage (~130 ms). The
  // sink's `park` group has nothing to do but wait: it must park, as it did before the
  // stop, not busy-spin (docs/runtime.md: never busy-spin more threads than cores). This
  // compares CPU time with elapsed time, a ratio near 0 when parked and near 1 when
  // spinning; a loaded machine can only lower it.
  std::unique_ptr<Graph> graph = Load(
      "name: drain\n"
      "groups: {a: {wait: park}, b: {wait: park}, c: {wait: park}}\n"
      "stages:\n"
      "  src: {kind: CounterSource, group: a, params: {rate_hz: 0}}\n"
      "  slow: {kind: SlowPass, group: b, params: {sleep_us: 2000}}\n"
      "  sink: {kind: CollectSink, group: c}\n"
      "connections:\n"
      "  - {from: src.out, to: slow.in, capacity: 64, overflow: block}\n"
      "  - {from: slow.out, to: sink.in, capacity: 4, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  executor.Start();
  const EdgeBase& queue = EdgeNamed(*graph, "src.out->slow.in");
  ASSERT_TRUE(PollUntil([&] { return queue.metrics().pushed.Get() >= 64; }));
  const double cpu0 = ProcessCpuSeconds();
  const auto wall0 = std::chrono::steady_clock::now();
  executor.RequestStop();
  ASSERT_TRUE(executor.WaitFor(kHangNs));
  const double cpu = ProcessCpuSeconds() - cpu0;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  executor.Join();
  std::printf("[   INFO   ] drain: %.3f s CPU over %.3f s\n", cpu, wall);
  EXPECT_LT(cpu, 0.5 * wall) << "idle groups busy-spin while the graph drains after RequestStop";
  const auto emitted =
      static_cast<std::int64_t>(graph->FindStage("src")->metrics().processed.Get());
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(0, emitted));
}

TEST(Shutdown, DestructorStopsARunningGraph) {
  std::unique_ptr<Graph> graph = Load(EndlessGraph("realtime"));
  ASSERT_TRUE(graph);
  {
    Executor executor(*graph, RunOptions{});
    executor.Start();
    const Stage& sink = *graph->FindStage("sink");
    ASSERT_TRUE(PollUntil([&] { return sink.metrics().processed.Get() >= 5; }));
  }  // ~Executor stops and joins
  const std::uint64_t emitted = graph->FindStage("src")->metrics().processed.Get();
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values.size(), emitted);
}

TEST(Shutdown, StartErrorNamesTheStageAndStartsNoThread) {
  std::unique_ptr<Graph> graph = Load(
      "name: bad_start\n"
      "stages:\n"
      "  src: {kind: CounterSource, params: {count: 10}}\n"
      "  opener: {kind: BadStart}\n"
      "connections:\n"
      "  - {from: src.out, to: opener.in}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  // The executor names the stage and keeps the parameter the stage blamed.
  EXPECT_CONFIG_ERROR(executor.Start(), "path", "stage 'opener': path = missing.bin: cannot open");
  EXPECT_TRUE(executor.finished());
  EXPECT_EQ(graph->FindStage("src")->metrics().processed.Get(), 0u);
}

// ---- a stage that throws stops the graph ------------------------------------------------

std::string ThrowGraph(const char* clock, const char* source_params, std::int64_t throw_at) {
  return std::string("name: throws\nclock: ") + clock +
         "\n"
         "groups: {a: {wait: spin_then_park}, b: {wait: park}, c: {wait: spin}}\n"
         "stages:\n"
         "  src: {kind: TestSource, group: a, params: " +
         source_params +
         "}\n"
         "  p1: {kind: Pass, group: b, params: {throw_at: " +
         std::to_string(throw_at) +
         "}}\n"
         "  p2: {kind: Pass, group: c}\n"
         "  sink: {kind: CollectSink, group: c}\n"
         "connections:\n"
         "  - {from: src.out, to: p1.in, capacity: 4, overflow: block}\n"
         "  - {from: p1.out, to: p2.in, capacity: 4, overflow: block}\n"
         "  - {from: p2.out, to: sink.in, capacity: 4, overflow: block}\n";
}

TEST(StageFailure, ThrowStopsAnEndlessRealtimeGraph) {
  std::unique_ptr<Graph> graph = Load(ThrowGraph("realtime", "{rate_hz: 0}", 50));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(kHangNs)) << "a failing stage did not stop the graph";
  executor.Join();
  const std::optional<StageFailure> failure = executor.failure();
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->stage, "p1");
  EXPECT_NE(failure->message.find("value 50 is not allowed"), std::string::npos)
      << failure->message;
  // No drain after a failure, but nothing past the failure either, and order is kept.
  const std::vector<std::int64_t>& values = StageOf<CollectSink>(*graph, "sink").values;
  EXPECT_LE(values.size(), 50u);
  EXPECT_EQ(values, Iota(0, static_cast<std::int64_t>(values.size())));
}

TEST(StageFailure, ThrowStopsASimulatedGraph) {
  std::unique_ptr<Graph> graph = Load(ThrowGraph("simulated", "{rate_hz: 1000}", 50));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(kHangNs)) << "a failing stage did not stop the graph";
  executor.Join();
  const std::optional<StageFailure> failure = executor.failure();
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->stage, "p1");
  EXPECT_NE(failure->message.find("value 50 is not allowed"), std::string::npos)
      << failure->message;
  // Lockstep: everything before frame 50 went all the way through.
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(0, 50));
  EXPECT_EQ(graph->FindStage("src")->metrics().processed.Get(), 51u);
}

TEST(StageFailure, ThrowingSourceStopsTheGraph) {
  for (const char* clock : {"realtime", "simulated"}) {
    SCOPED_TRACE(clock);
    std::unique_ptr<Graph> graph = Load(ThrowGraph(clock, "{rate_hz: 0, throw_at: 30}", -1));
    ASSERT_TRUE(graph);
    Executor executor(*graph, RunOptions{0, 0, true, 32});
    executor.Start();
    ASSERT_TRUE(executor.WaitFor(kHangNs)) << "a failing source did not stop the graph";
    executor.Join();
    const std::optional<StageFailure> failure = executor.failure();
    ASSERT_TRUE(failure);
    EXPECT_EQ(failure->stage, "src");
    EXPECT_NE(failure->message.find("source broke at frame 30"), std::string::npos)
        << failure->message;
    const std::vector<std::int64_t>& values = StageOf<CollectSink>(*graph, "sink").values;
    EXPECT_LE(values.size(), 30u);
    EXPECT_EQ(values, Iota(0, static_cast<std::int64_t>(values.size())));
    if (std::string(clock) == "simulated") {
      EXPECT_EQ(values.size(), 30u);  // lockstep: all of 0..29 went through
    }
  }
}

TEST(StageFailure, ThrowWhileUpstreamIsBlockedOnAFullEdge) {
  // The sink side is slow, so the source's edges are full (it idles, waiting for room)
  // when p2 throws: the failure must still end every thread.
  std::unique_ptr<Graph> graph = Load(
      "name: blocked\n"
      "groups: {a: {wait: park}, b: {wait: spin_then_park}}\n"
      "stages:\n"
      "  src: {kind: CounterSource, group: a, params: {rate_hz: 0}}\n"
      "  p1: {kind: Pass, group: a}\n"
      "  p2: {kind: Pass, group: b, params: {throw_at: 40}}\n"
      "  sink: {kind: SlowSink, group: b, params: {sleep_us: 100}}\n"
      "connections:\n"
      "  - {from: src.out, to: p1.in, capacity: 2, overflow: block}\n"
      "  - {from: p1.out, to: p2.in, capacity: 2, overflow: block}\n"
      "  - {from: p2.out, to: sink.in, capacity: 2, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(kHangNs)) << "a failing stage did not stop the graph";
  executor.Join();
  const std::optional<StageFailure> failure = executor.failure();
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->stage, "p2");
  EXPECT_NE(failure->message.find("value 40"), std::string::npos) << failure->message;
}

TEST(StageFailure, StopErrorIsReportedWithTheStageName) {
  std::unique_ptr<Graph> graph = Load(
      "name: bad_stop\n"
      "stages:\n"
      "  src: {kind: CounterSource, params: {rate_hz: 0, count: 10}}\n"
      "  sink: {kind: BadStop}\n"
      "connections:\n"
      "  - {from: src.out, to: sink.in}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 0, true, 32});
  ASSERT_TRUE(RunToEnd(executor));
  const std::optional<StageFailure> failure = executor.failure();
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->stage, "sink");
  EXPECT_NE(failure->message.find("flush failed"), std::string::npos) << failure->message;
  EXPECT_EQ(graph->FindStage("sink")->metrics().processed.Get(), 10u);  // ran to the end
}

// ---- run bounds ------------------------------------------------------------------------

/// Frames a source with period `period_ns` emits in `duration_ns` under the simulated
/// clock: one at t = 0, then one per period while t < duration.
std::int64_t FramesIn(std::int64_t duration_ns, std::int64_t period_ns) {
  return (duration_ns + period_ns - 1) / period_ns;
}

TEST(RunBounds, SimulatedDurationGivesAnExactFrameCount) {
  const SimResult r = RunTactile(1, RunOptions{1.0, 0, false, 32});
  EXPECT_EQ(r.emitted, static_cast<std::uint64_t>(FramesIn(kSecondNs, 1'000'000)));
  EXPECT_EQ(r.emitted, 1000u);
  EXPECT_EQ(r.received, 1000u);
  EXPECT_EQ(r.late, 0u);  // simulated time is never late
  // 1.9 kHz: the period rounds to 526'316 ns, 1900 frames start before t = 1 s.
  const SimResult fast = RunTactile(1, RunOptions{1.0, 0, false, 32}, 1900);
  EXPECT_EQ(fast.received, static_cast<std::uint64_t>(FramesIn(kSecondNs, 526'316)));
  EXPECT_EQ(fast.received, 1900u);
}

TEST(RunBounds, SimulatedDurationWithAPeriodThatDoesNotDivideIt) {
  // 300 Hz: period 3'333'333 ns, frames at 0, 3.33 ms, ..., 99.99999 ms: 31 in 0.1 s.
  for (const double duration_s : {0.1, 0.5, 0.0105}) {
    SCOPED_TRACE(duration_s);
    std::unique_ptr<Graph> graph = Load(
        "name: d\nclock: simulated\nstages:\n"
        "  src: {kind: CounterSource, params: {rate_hz: 300}}\n"
        "  sink: {kind: CollectSink}\n"
        "connections:\n  - {from: src.out, to: sink.in}\n");
    ASSERT_TRUE(graph);
    Executor executor(*graph, RunOptions{duration_s, 0, false, 32});
    ASSERT_TRUE(RunToEnd(executor));
    const auto expected =
        FramesIn(static_cast<std::int64_t>(duration_s * 1e9), graph->FindStage("src")->period_ns());
    EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(0, expected));
  }
}

TEST(RunBounds, SimulatedMaxFrames) {
  EXPECT_EQ(RunTactile(1, RunOptions{0, 500, false, 32}).received, 500u);
  // Whichever bound comes first.
  EXPECT_EQ(RunTactile(1, RunOptions{1.0, 300, false, 32}).received, 300u);
  EXPECT_EQ(RunTactile(1, RunOptions{0.2, 500, false, 32}).received, 200u);
}

TEST(RunBounds, MaxFramesBoundsEverySourceRealtime) {
  std::unique_ptr<Graph> graph = Load(
      "name: two_sources\n"
      "groups: {a: {wait: spin_then_park}, b: {wait: park}}\n"
      "stages:\n"
      "  fast: {kind: CounterSource, group: a, params: {rate_hz: 0}}\n"
      "  slow: {kind: CounterSource, group: b, params: {rate_hz: 0, start: 1000}}\n"
      "  sah: {kind: SampleAndHold, group: a}\n"
      "  sink: {kind: CollectSink, group: b}\n"
      "  slow_sink: {kind: CollectSink, group: b}\n"
      "connections:\n"
      "  - {from: fast.out, to: sah.fast, capacity: 4, overflow: block}\n"
      "  - {from: slow.out, to: sah.slow, capacity: 2}\n"
      "  - {from: slow.out, to: slow_sink.in, capacity: 4, overflow: block}\n"
      "  - {from: sah.out, to: sink.in, capacity: 4, overflow: block}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0, 100, true, 32});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  EXPECT_EQ(graph->FindStage("fast")->metrics().processed.Get(), 100u);
  EXPECT_EQ(graph->FindStage("slow")->metrics().processed.Get(), 100u);
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values.size(), 100u);
  EXPECT_EQ(StageOf<CollectSink>(*graph, "slow_sink").values, Iota(1000, 100));
}

TEST(RunBounds, RealtimeDurationEndsTheRun) {
  std::unique_ptr<Graph> graph = Load(ChainGraph(kLayouts[2], "realtime", 1000, 0, 0));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{0.05, 0, false, 32});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  const std::vector<std::int64_t>& values = StageOf<CollectSink>(*graph, "sink").values;
  EXPECT_FALSE(values.empty());
  EXPECT_EQ(values, Iota(11, static_cast<std::int64_t>(values.size())));
  EXPECT_EQ(values.size(), graph->FindStage("src")->metrics().processed.Get());
}

TEST(RunBounds, LateFramesAreCountedRealtime) {
  // Frame 1 sleeps 10 ms in a 1 kHz source: at least 8 deadlines are missed by then. The
  // bound only goes one way (a slower machine misses more), so this is not a timing test.
  std::unique_ptr<Graph> graph = Load(
      "name: late\n"
      "stages:\n"
      "  src: {kind: TestSource, params: {rate_hz: 1000, count: 5, sleep_at: 1, sleep_ms: 10}}\n"
      "  sink: {kind: CollectSink}\n"
      "connections:\n  - {from: src.out, to: sink.in}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_FALSE(executor.failure()) << Describe(executor.failure());
  EXPECT_GE(graph->FindStage("src")->metrics().late_frames.Get(), 1u);
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(0, 5));  // late, not lost
}

TEST(RunBounds, SimulatedTimeIsNeverLate) {
  std::unique_ptr<Graph> graph = Load(
      "name: late\nclock: simulated\n"
      "stages:\n"
      "  src: {kind: TestSource, params: {rate_hz: 1000, count: 5, sleep_at: 1, sleep_ms: 10}}\n"
      "  sink: {kind: CollectSink}\n"
      "connections:\n  - {from: src.out, to: sink.in}\n");
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_EQ(graph->FindStage("src")->metrics().late_frames.Get(), 0u);
  EXPECT_EQ(StageOf<CollectSink>(*graph, "sink").values, Iota(0, 5));
  // The 10 ms sleep did not move simulated time: 5 frames at 1 kHz span 4-5 ms of it.
  EXPECT_GE(executor.ElapsedNs(), 4'000'000);
  EXPECT_LE(executor.ElapsedNs(), 5'000'000);
}

// ---- the catalog ------------------------------------------------------------------------

void ExpectEveryKindConstructsFromDefaults(const Catalog& catalog) {
  ASSERT_FALSE(catalog.kinds().empty());
  for (const KindInfo& kind : catalog.kinds()) {
    SCOPED_TRACE(kind.kind);
    for (const YAML::Node& params : {YAML::Node(), YAML::Node(YAML::NodeType::Map)}) {
      std::vector<ParamProblem> problems;
      std::unique_ptr<Stage> stage = kind.make(params, problems);
      for (const ParamProblem& p : problems) ADD_FAILURE() << p.field << ": " << p.message;
      ASSERT_TRUE(stage != nullptr);
      EXPECT_EQ(stage->kind(), kind.kind);
      EXPECT_EQ(stage->is_source(), kind.is_source);
      const std::vector<PortInfo> ports = DescribePorts(*stage);
      ASSERT_EQ(ports.size(), kind.ports.size());
      for (std::size_t i = 0; i < ports.size(); ++i) {
        EXPECT_EQ(ports[i].name, kind.ports[i].name);
        EXPECT_EQ(ports[i].type, kind.ports[i].type);
      }
    }
  }
}

TEST(Catalog, EveryBuiltinKindConstructsFromDefaults) {
  ExpectEveryKindConstructsFromDefaults(BuiltinCatalog());
  EXPECT_NE(BuiltinCatalog().Find("TactileSim"), nullptr);
  EXPECT_NE(BuiltinCatalog().Find("FrameSink"), nullptr);
}

TEST(Catalog, EveryTestKindConstructsFromDefaults) {
  ExpectEveryKindConstructsFromDefaults(testing::TestCatalog());
}

}  // namespace
}  // namespace vtp
