// Large payloads travel by pool slot (pipeline/message_pool.h): read in place, shared by a
// fan-out, returned by the last reader or by an eviction, never exhausted by what the
// edges and ports can hold; and the same through the executor across threads (this test
// carries the "concurrency" label, so it also runs under TSan). Also the executor's
// sampled timing (RunOptions::timing_every).

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/catalog.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/message_pool.h"
#include "pipeline/stage.h"

namespace vtp {
namespace {

/// 2 KiB: pooled.
struct Big {
  static constexpr std::string_view kTypeName = "Big";
  std::int64_t id = 0;
  std::array<std::int64_t, 255> words{};
};
static_assert(kPooledPayload<Big>);

Big MakeBig(std::int64_t id) {
  Big b;
  b.id = id;
  for (std::size_t i = 0; i < b.words.size(); ++i) b.words[i] = id * 1000 + static_cast<int>(i);
  return b;
}
bool Intact(const Big& b) {
  for (std::size_t i = 0; i < b.words.size(); ++i) {
    if (b.words[i] != b.id * 1000 + static_cast<int>(i)) return false;
  }
  return true;
}

/// A stage with one Big output and one Big input, for wiring by hand.
class Node final : public StageOf<Node> {
 public:
  static constexpr std::string_view kKind = "Node";
  void Process() override {}
  OutputPort<Big> out{*this, "out"};
  InputPort<Big> in{*this, "in"};
};

TEST(PooledMessages, AFanOutReadsTheSameSlotInPlace) {
  Node producer, a, b;
  producer.set_name("p");
  a.set_name("a");
  b.set_name("b");
  SimulatedClock clock;
  for (Stage* s :
       {static_cast<Stage*>(&producer), static_cast<Stage*>(&a), static_cast<Stage*>(&b)}) {
    s->set_clock(&clock);
  }
  auto ea = ConnectPorts(producer.out, a.in, 4, Overflow::kBlock);
  auto eb = ConnectPorts(producer.out, b.in, 4, Overflow::kBlock);
  producer.out.Emit(MakeBig(7), 70);
  const Message<Big>* ma = a.in.ReadInPlace();
  const Message<Big>* mb = b.in.ReadInPlace();
  ASSERT_NE(ma, nullptr);
  ASSERT_NE(mb, nullptr);
  EXPECT_EQ(ma, mb) << "both readers see the one slot";
  EXPECT_EQ(ma->payload.id, 7);
  EXPECT_TRUE(Intact(ma->payload));
  EXPECT_EQ(ma->origin_ns, 70);
  EXPECT_EQ(ma->seq, 0u);
  EXPECT_EQ(a.in.ReadInPlace(), nullptr);
}

TEST(PooledMessages, SlotsComeBackSoThePoolNeverRunsOut) {
  Node producer, consumer;
  SimulatedClock clock;
  producer.set_clock(&clock);
  consumer.set_clock(&clock);
  auto edge = ConnectPorts(producer.out, consumer.in, 8, Overflow::kBlock);
  const auto& pool = static_cast<Edge<Big>&>(*edge).pool();
  ASSERT_NE(pool, nullptr);
  EXPECT_EQ(pool->capacity(), 1u + 8u + 2u) << "prepared + the edge + the reader's two";
  // Far more messages than slots, read by all three ways, each checked.
  std::int64_t next_read = 0;
  for (std::int64_t k = 0; k < 1000; ++k) {
    if (k % 3 == 0) {
      Big& b = producer.out.Prepare();
      b = MakeBig(k);
      producer.out.EmitPrepared(k);
    } else {
      producer.out.Emit(MakeBig(k), k);
    }
    if (k % 8 != 7) continue;  // let the edge fill up, then drain it
    while (true) {
      if (next_read % 2 == 0) {
        const Message<Big>* m = consumer.in.ReadInPlace();
        if (m == nullptr) break;
        EXPECT_EQ(m->payload.id, next_read);
        EXPECT_TRUE(Intact(m->payload));
      } else {
        Message<Big> copy;
        if (!consumer.in.Read(copy)) break;
        EXPECT_EQ(copy.payload.id, next_read);
        EXPECT_EQ(copy.seq, static_cast<std::uint64_t>(next_read));
        EXPECT_TRUE(Intact(copy.payload));
      }
      ++next_read;
    }
  }
  EXPECT_EQ(next_read, 1000);
}

TEST(PooledMessages, ThePoolHandsOutTheSlotsGivenBackFirst) {
  // The slots readers gave back are the ones still in the cache: they are reused before
  // the reserve, newest first, and the reserve only when none is back.
  MessagePool<Big> pool;
  pool.Reserve(4);
  PoolSlot<Big>* first = pool.Acquire();
  PoolSlot<Big>* second = pool.Acquire();
  EXPECT_NE(first, second);
  for (PoolSlot<Big>* slot : {first, second}) {
    slot->refs.store(1, std::memory_order_relaxed);
    MessagePool<Big>::Release(&pool, slot);
  }
  EXPECT_EQ(pool.Acquire(), second);
  EXPECT_EQ(pool.Acquire(), first);
  PoolSlot<Big>* third = pool.Acquire();
  PoolSlot<Big>* fourth = pool.Acquire();
  for (PoolSlot<Big>* slot : {third, fourth}) {
    EXPECT_NE(slot, first);
    EXPECT_NE(slot, second);
  }
  EXPECT_NE(third, fourth);
  EXPECT_THROW(pool.Acquire(), std::logic_error) << "four slots, four in use";
}

TEST(PooledMessages, EvictionAndLatestGiveTheirSlotsBack) {
  Node producer, consumer;
  SimulatedClock clock;
  producer.set_clock(&clock);
  consumer.set_clock(&clock);
  auto edge = ConnectPorts(producer.out, consumer.in, 4, Overflow::kDropOldest);
  // No reader for 1000 messages: the evictions must return the slots (11 in the pool).
  for (std::int64_t k = 0; k < 1000; ++k) producer.out.Emit(MakeBig(k), k);
  EXPECT_EQ(edge->metrics().dropped_oldest.Get(), 996u);
  const Message<Big>* latest = consumer.in.Latest();
  ASSERT_NE(latest, nullptr);
  EXPECT_EQ(latest->payload.id, 999);
  EXPECT_TRUE(Intact(latest->payload));
  // The held message stays valid and unchanged while newer ones come and go.
  for (std::int64_t k = 1000; k < 1100; ++k) {
    producer.out.Emit(MakeBig(k), k);
    latest = consumer.in.Latest();
    ASSERT_NE(latest, nullptr);
    EXPECT_EQ(latest->payload.id, k);
    EXPECT_TRUE(Intact(latest->payload));
  }
}

TEST(PooledMessages, ADroppedNewestMessageReturnsItsSlot) {
  Node producer, consumer;
  SimulatedClock clock;
  producer.set_clock(&clock);
  consumer.set_clock(&clock);
  auto edge = ConnectPorts(producer.out, consumer.in, 2, Overflow::kDropNewest);
  for (std::int64_t k = 0; k < 500; ++k) producer.out.Emit(MakeBig(k), k);
  EXPECT_EQ(edge->metrics().dropped_newest.Get(), 498u);
  Message<Big> m;
  ASSERT_TRUE(consumer.in.Read(m));
  EXPECT_EQ(m.payload.id, 0);
  ASSERT_TRUE(consumer.in.Read(m));
  EXPECT_EQ(m.payload.id, 1);
  EXPECT_FALSE(consumer.in.Read(m));
}

TEST(PooledMessages, AnUnconnectedPortEmitsNothingAndStillNumbers) {
  Node producer;
  SimulatedClock clock;
  producer.set_clock(&clock);
  Big& b = producer.out.Prepare();
  b.id = 3;
  producer.out.EmitPrepared(1);
  producer.out.Emit(MakeBig(4), 2);  // no edge, no pool: nothing to do, nothing thrown
  SUCCEED();
}

// ---- through the executor ---------------------------------------------------------------

struct BigSourceParams {
  std::int64_t count = 1;
  template <class V>
  void Visit(V& v) {
    v("count", count, "messages").AtLeast(1);
  }
};
class BigSource final : public StageOf<BigSource> {
 public:
  using Params = BigSourceParams;
  static constexpr std::string_view kKind = "BigSource";
  static constexpr std::string_view kDoc = "emits Big messages, built in place";
  explicit BigSource(const Params& p) : p_(p) {}
  std::int64_t period_ns() const override { return 0; }
  void Process() override {
    Big& b = out.Prepare();
    b = MakeBig(next_);
    out.EmitPrepared(next_);
    if (++next_ >= p_.count) Finish();
  }
  OutputPort<Big> out{*this, "out"};

 private:
  Params p_;
  std::int64_t next_ = 0;
};

/// Adds 1 to the id, reading in place and writing in place.
class BigPass final : public StageOf<BigPass> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "BigPass";
  static constexpr std::string_view kDoc = "forwards Big messages, id + 1";
  explicit BigPass(const Params&) {}
  void Process() override {
    const Message<Big>* m = in.ReadInPlace();
    if (m == nullptr) return;
    if (!Intact(m->payload)) CountBadInput();
    out.Prepare() = MakeBig(m->payload.id + 1);
    out.EmitPrepared(m->origin_ns);
  }
  InputPort<Big> in{*this, "in"};
  OutputPort<Big> out{*this, "out"};
};

class BigSink final : public StageOf<BigSink> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "BigSink";
  static constexpr std::string_view kDoc = "keeps the ids";
  explicit BigSink(const Params&) {}
  void Start() override { ids.reserve(1 << 16); }
  void Process() override {
    const Message<Big>* m = in.ReadInPlace();
    if (m == nullptr) return;
    if (!Intact(m->payload) || m->origin_ns + 2 != m->payload.id) CountBadInput();
    ids.push_back(m->payload.id);
  }
  InputPort<Big> in{*this, "in"};
  std::vector<std::int64_t> ids;
};

const Catalog& BigCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<BigSource>();
    c.Add<BigPass>();
    c.Add<BigSink>();
    return c;
  }();
  return catalog;
}

std::string ChainYaml(const std::string& clock, std::int64_t count, int capacity) {
  const std::string edge = ", capacity: " + std::to_string(capacity) + ", overflow: block}";
  return "name: pooled\nclock: " + clock +
         "\ngroups: {a: {wait: spin_then_park}, b: {wait: park}, c: {wait: spin_then_park}}\n"
         "stages:\n"
         "  src: {kind: BigSource, group: a, params: {count: " +
         std::to_string(count) +
         "}}\n"
         "  p1: {kind: BigPass, group: b}\n"
         "  p2: {kind: BigPass, group: c}\n"
         "  s1: {kind: BigSink, group: a}\n"
         "  s2: {kind: BigSink, group: b}\n"
         "connections:\n"
         "  - {from: src.out, to: p1.in" +
         edge + "\n  - {from: p1.out, to: p2.in" + edge + "\n  - {from: p2.out, to: s1.in" + edge +
         "\n  - {from: p2.out, to: s2.in" + edge + "\n";
}

#if defined(__SANITIZE_THREAD__)
constexpr std::int64_t kMessages = 4'000;
#else
constexpr std::int64_t kMessages = 40'000;
#endif

TEST(PooledMessages, AcrossThreadsEveryMessageArrivesIntactAndInOrder) {
  std::unique_ptr<Graph> graph =
      Graph::FromText(ChainYaml("realtime", kMessages, 8), "pooled.yaml", BigCatalog());
  Executor executor(*graph, RunOptions{});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(120'000'000'000));
  executor.Join();
  ASSERT_FALSE(executor.failure()) << executor.failure()->message;
  for (const char* name : {"s1", "s2"}) {
    const auto& sink = static_cast<const BigSink&>(*graph->FindStage(name));
    ASSERT_EQ(sink.ids.size(), static_cast<std::size_t>(kMessages)) << name;
    for (std::size_t k = 0; k < sink.ids.size(); ++k) {
      ASSERT_EQ(sink.ids[k], static_cast<std::int64_t>(k) + 2) << name << " message " << k;
    }
    EXPECT_EQ(sink.metrics().bad_inputs.Get(), 0u) << name;
  }
  EXPECT_EQ(graph->FindStage("p2")->metrics().bad_inputs.Get(), 0u);
}

// ---- sampled timing ---------------------------------------------------------------------

TEST(SampledTiming, RealTimeRunsTimeEveryNthCallAndCountEveryOne) {
  std::unique_ptr<Graph> graph =
      Graph::FromText(ChainYaml("realtime", 1000, 16), "pooled.yaml", BigCatalog());
  RunOptions options;
  options.timing_every = 8;
  Executor executor(*graph, options);
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(60'000'000'000));
  executor.Join();
  ASSERT_FALSE(executor.failure());
  for (const Stage* stage : graph->stages()) {
    const std::uint64_t processed = stage->metrics().processed.Get();
    EXPECT_GE(processed, 1000u) << stage->name();
    // The first call is timed, then every 8th.
    EXPECT_EQ(stage->metrics().process_ns.Summarize().count, (processed + 7) / 8) << stage->name();
  }
  // Sinks time their reads on the timed calls only, so fewer latencies than messages.
  const LatencySummary sink_latency = graph->FindStage("s1")->metrics().latency_ns.Summarize();
  EXPECT_GT(sink_latency.count, 0u);
  EXPECT_LT(sink_latency.count, 1000u);
  for (const auto& edge : graph->edges()) EXPECT_EQ(edge->metrics().popped.Get(), 1000u);
}

TEST(SampledTiming, SimulatedRunsTimeEveryCall) {
  std::unique_ptr<Graph> graph =
      Graph::FromText(ChainYaml("simulated", 300, 16), "pooled.yaml", BigCatalog());
  Executor executor(*graph, RunOptions{});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(60'000'000'000));
  executor.Join();
  ASSERT_FALSE(executor.failure());
  for (const Stage* stage : graph->stages()) {
    EXPECT_EQ(stage->metrics().process_ns.Summarize().count, stage->metrics().processed.Get())
        << stage->name();
  }
  for (const auto& edge : graph->edges()) {
    EXPECT_EQ(edge->metrics().latency_ns.Summarize().count, 300u) << edge->name();
  }
}

}  // namespace
}  // namespace vtp
