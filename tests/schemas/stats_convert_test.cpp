#include "schemas/stats_convert.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "pipeline/executor.h"
#include "pipeline/stats_report.h"
#include "tests/testing/test_stages.h"

namespace vtp {
namespace {

constexpr std::int64_t kCount = 250;

std::unique_ptr<Graph> CountingGraph() {
  return Graph::FromText(
      "name: counting\n"
      "clock: simulated\n"
      "stages:\n"
      "  src: {kind: CounterSource, params: {rate_hz: 1000, count: " +
          std::to_string(kCount) +
          "}}\n"
          "  pass: {kind: Pass, params: {add: 1}}\n"
          "  sink: {kind: CollectSink}\n"
          "connections:\n"
          "  - {from: src.out, to: pass.in, capacity: 8, overflow: block}\n"
          "  - {from: pass.out, to: sink.in, capacity: 4, overflow: drop_oldest}\n",
      "counting.yaml", testing::TestCatalog());
}

TEST(StatsConvert, LatencySummaryRoundTrips) {
  LatencySummary in{12, 1.5e3, 1000, 2000, 3000, 4000};
  v1::LatencySummary proto;
  ToProto(in, &proto);
  std::string bytes;
  ASSERT_TRUE(proto.SerializeToString(&bytes));
  v1::LatencySummary parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));
  LatencySummary out;
  ASSERT_TRUE(FromProto(parsed, &out));
  EXPECT_EQ(out.count, 12u);
  EXPECT_EQ(out.mean_ns, 1.5e3);
  EXPECT_EQ(out.p50_ns, 1000u);
  EXPECT_EQ(out.p99_ns, 2000u);
  EXPECT_EQ(out.p999_ns, 3000u);
  EXPECT_EQ(out.max_ns, 4000u);
}

TEST(StatsConvert, SnapshotOfARunMatchesItsMetrics) {
  std::unique_ptr<Graph> graph = CountingGraph();
  ASSERT_NE(graph, nullptr);
  Executor executor(*graph, RunOptions{});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(20'000'000'000));
  executor.Join();
  const std::int64_t elapsed_ns = executor.ElapsedNs();

  v1::Stats stats;
  StatsToProto(*graph, elapsed_ns, &stats);
  std::string bytes;
  ASSERT_TRUE(stats.SerializeToString(&bytes));
  v1::Stats parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));

  EXPECT_EQ(parsed.graph(), "counting");
  EXPECT_EQ(parsed.clock(), "simulated");
  EXPECT_DOUBLE_EQ(parsed.elapsed_s(), static_cast<double>(elapsed_ns) / 1e9);
  EXPECT_FALSE(parsed.has_failure());
  ASSERT_EQ(parsed.stages_size(), 3);
  EXPECT_EQ(parsed.stages(0).name(), "src");
  EXPECT_EQ(parsed.stages(0).kind(), "CounterSource");
  EXPECT_EQ(parsed.stages(2).name(), "sink");
  for (int i = 0; i < 3; ++i) {
    const Stage& stage = *graph->stages()[static_cast<std::size_t>(i)];
    const v1::StageStats& s = parsed.stages(i);
    EXPECT_EQ(s.processed(), stage.metrics().processed.Get()) << s.name();
    EXPECT_GE(s.processed(), static_cast<std::uint64_t>(kCount)) << s.name();
    EXPECT_EQ(s.bad_inputs(), 0u);
    EXPECT_EQ(s.process_ns().count(), stage.metrics().process_ns.Summarize().count);
    EXPECT_EQ(s.latency_ns().p99_ns(), stage.metrics().latency_ns.Summarize().p99_ns);
    EXPECT_GT(s.rate_hz(), 0.0);
  }
  ASSERT_EQ(parsed.edges_size(), 2);
  for (int i = 0; i < 2; ++i) {
    const EdgeBase& edge = *graph->edges()[static_cast<std::size_t>(i)];
    const v1::EdgeStats& e = parsed.edges(i);
    EXPECT_EQ(e.name(), edge.name());
    EXPECT_EQ(e.overflow(), OverflowName(edge.overflow()));
    EXPECT_EQ(e.capacity(), edge.capacity());
    EXPECT_EQ(e.pushed(), static_cast<std::uint64_t>(kCount));
    EXPECT_EQ(e.popped() + e.dropped_oldest() + e.dropped_newest() + e.depth(), e.pushed());
    EXPECT_EQ(e.depth(), 0u);  // drained
    EXPECT_LE(e.depth_high_water(), e.capacity());
    EXPECT_EQ(e.latency_ns().count(), e.popped());
  }
  // The same numbers as the JSON report.
  const std::string json = StatsReporter(*graph).Json(elapsed_ns);
  EXPECT_NE(json.find("\"processed\":" + std::to_string(parsed.stages(1).processed())),
            std::string::npos);
}

TEST(StatsConvert, FailureIsCarriedAndAReusedMessageIsReplaced) {
  std::unique_ptr<Graph> graph = CountingGraph();
  ASSERT_NE(graph, nullptr);
  v1::Stats stats;
  StatsToProto(*graph, 0, &stats, "pass", "value 3 is not allowed");
  ASSERT_TRUE(stats.has_failure());
  EXPECT_EQ(stats.failure().stage(), "pass");
  EXPECT_EQ(stats.failure().message(), "value 3 is not allowed");
  EXPECT_EQ(stats.stages(0).rate_hz(), 0.0);  // no time elapsed: no rate
  StatsToProto(*graph, 1'000'000'000, &stats);
  EXPECT_FALSE(stats.has_failure());
  EXPECT_EQ(stats.stages_size(), 3);
  EXPECT_EQ(stats.edges_size(), 2);
}

}  // namespace
}  // namespace vtp
