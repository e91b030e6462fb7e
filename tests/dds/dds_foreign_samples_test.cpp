// Samples from other applications, over real Fast DDS participants: a ContactSet over
// the limit of 8 contacts and one with a NaN force are skipped by DdsSubscribe and by
// `vtpipe echo` alike (the same check, WireType::Validate); a running graph's stats
// count DdsSubscribe's samples, not its polls; a sample without origin_ns takes its
// arrival as origin instead of being measured from time 0.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dds/bytes_writer.h"
#include "dds/participant.h"
#include "dds/qos_profile.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/stats_report.h"
#include "stages/builtin_catalog.h"
#include "tests/dds/contact_set_bytes.h"
#include "tests/dds/dds_stage_rigs.h"
#include "tests/testing/child_process.h"
#include "tests/testing/temp_path.h"
#include "vtp/tactile.pb.h"

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif

namespace vtp::io {
namespace {

using dds::testing::kDiscoveryTimeout;
using dds::testing::TestDomain;
using dds::testing::UniqueTopic;
using dds::testing::WaitUntil;
using testing::ContactSetBytes;
using ::testing::HasSubstr;
using testing::SubscribeParams;
using testing::SubscribeRig;

class NoIntraprocess : public ::testing::Environment {
 public:
  void SetUp() override { dds::SetIntraprocessDelivery(false); }
};
[[maybe_unused]] const auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new NoIntraprocess);

const WireType& ContactSetWire() { return *FindWireType("ContactSet"); }

struct ForeignWriter {
  explicit ForeignWriter(const std::string& topic)
      : participant({.domain_id = TestDomain(), .transport = dds::Transport::kShm}),
        writer(participant, topic, ContactSetWire().dds_type_name(),
               dds::QosProfileByName("state", 16)) {}
  bool Write(const std::string& bytes) {
    return writer.Write({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  }
  dds::Participant participant;
  dds::BytesWriter writer;
};

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

TEST(DdsForeignSamples, InvalidSamplesAreSkippedByDdsSubscribeAndEchoAlike) {
  const std::string topic = UniqueTopic("foreign");
  ForeignWriter other(topic);
  SubscribeRig sub(ContactSetWire(), SubscribeParams("ContactSet", topic, "shm", "state", 16));
  sub.subscribe.Start();
  ASSERT_TRUE(other.writer.WaitForReaders(1, kDiscoveryTimeout));
  ASSERT_TRUE(other.Write(ContactSetBytes(9, 1000)));  // over the limit of 8
  ASSERT_TRUE(other.Write(ContactSetBytes(2, 2000, std::numeric_limits<double>::quiet_NaN())));
  ASSERT_TRUE(other.Write(ContactSetBytes(3, 3000)));  // valid
  ASSERT_TRUE(sub.WaitFor(1));
  ASSERT_TRUE(WaitUntil([&] {
    sub.Poll();
    return sub.subscribe.metrics().bad_inputs.Get() == 2;
  })) << sub.subscribe.metrics().bad_inputs.Get();
  ASSERT_EQ(sub.collector.received().size(), 1u);
  EXPECT_EQ(sub.collector.envelopes()[0].origin_ns, 3000);

  // `vtpipe echo` as a late joiner of the transient-local writer: the same three samples.
  const std::string scratch = vtp::testing::TempPath("echo");
  const vtp::testing::ChildResult echo = vtp::testing::RunChild(
      {VTPIPE_BINARY, "echo", topic, "--type", "ContactSet", "--qos", "state", "--transport", "shm",
       "--domain", std::to_string(TestDomain()), "--count", "1"},
      scratch);
  EXPECT_EQ(echo.exit_code, 0) << echo.err;
  EXPECT_EQ(Lines(echo.out), 1) << echo.out;
  EXPECT_THAT(echo.out, HasSubstr("origin_ns: 3000")) << echo.out;
  EXPECT_THAT(echo.err, HasSubstr("ContactSet.contacts")) << echo.err;  // the count's reason
  EXPECT_THAT(echo.err, HasSubstr("nan")) << echo.err;                  // the force's
  EXPECT_THAT(echo.err, HasSubstr("2 invalid skipped")) << echo.err;
}

/// A graph that subscribes to `topic` (polling every 1 ms, real time) into a ContactSink.
std::unique_ptr<Graph> SubscribingGraph(const std::string& topic) {
  std::ostringstream yaml;
  yaml << "name: foreign\nclock: realtime\nstages:\n"
       << "  from_dds:\n    kind: DdsSubscribe\n    params: {topic: " << topic
       << ", type: ContactSet, qos: state, transport: shm, domain_id: " << TestDomain()
       << ", poll_period_ms: 1}\n"
       << "  sink:\n    kind: ContactSink\n"
       << "connections:\n  - {from: from_dds.out, to: sink.contacts, overflow: block}\n";
  return Graph::FromText(yaml.str(), "foreign.yaml", BuiltinCatalog());
}

TEST(DdsForeignSamples, StatsCountSamplesNotPolls) {
  const std::string topic = UniqueTopic("stats");
  ForeignWriter other(topic);
  std::unique_ptr<Graph> graph = SubscribingGraph(topic);
  Executor executor(*graph, RunOptions{});
  executor.Start();
  Stage& from_dds = *graph->FindStage("from_dds");
  Stage& sink = *graph->FindStage("sink");
  ASSERT_TRUE(other.writer.WaitForReaders(1, kDiscoveryTimeout));
  ASSERT_TRUE(WaitUntil([&] { return from_dds.metrics().processed.Get() >= 50; }));
  for (int i = 1; i <= 5; ++i) ASSERT_TRUE(other.Write(ContactSetBytes(1, 1000 * i)));
  ASSERT_TRUE(WaitUntil([&] { return sink.metrics().processed.Get() >= 5; }));
  executor.RequestStop();
  executor.Join();
  ASSERT_FALSE(executor.failure().has_value());

  EXPECT_GE(from_dds.metrics().processed.Get(), 50u);  // polls
  EXPECT_EQ(MessagesOf(from_dds), 5u);                 // samples
  EXPECT_EQ(MessagesOf(sink), 5u);
  StatsReporter reporter(*graph);
  std::istringstream table(reporter.Table(executor.ElapsedNs()));
  std::string line;
  bool row = false;
  while (std::getline(table, line)) {
    std::istringstream words(line);
    std::string name, msgs;
    words >> name >> msgs;
    if (name == "from_dds") {
      row = true;
      EXPECT_EQ(msgs, "5") << line;
    }
    if (name == "from_dds:") {
      EXPECT_THAT(line, HasSubstr("samples 5 no_origin 0")) << line;
    }
  }
  EXPECT_TRUE(row);
  const nlohmann::json json = nlohmann::json::parse(reporter.Json(executor.ElapsedNs()));
  EXPECT_EQ(json["stages"][0]["name"], "from_dds");
  EXPECT_EQ(json["stages"][0]["messages"], 5);
  EXPECT_EQ(json["stages"][0]["counters"]["samples"], 5);
}

TEST(DdsForeignSamples, ASampleWithoutOriginTakesItsArrivalAsOrigin) {
  const std::string topic = UniqueTopic("no_origin");
  ForeignWriter other(topic);
  SubscribeRig sub(ContactSetWire(), SubscribeParams("ContactSet", topic, "shm", "state", 16));
  sub.clock.Set(7'000'000'000);  // the subscriber's graph has run 7 s
  sub.subscribe.Start();
  ASSERT_TRUE(other.writer.WaitForReaders(1, kDiscoveryTimeout));
  ASSERT_TRUE(other.Write(ContactSetBytes(1, 0)));              // no origin
  ASSERT_TRUE(other.Write(ContactSetBytes(1, 6'999'000'000)));  // an origin of its own
  ASSERT_TRUE(sub.WaitFor(2));
  EXPECT_EQ(sub.collector.envelopes()[0].origin_ns, 7'000'000'000);  // its arrival, not 0
  EXPECT_EQ(sub.collector.envelopes()[1].origin_ns, 6'999'000'000);
  EXPECT_EQ(sub.subscribe.no_origin(), 1u);
  EXPECT_EQ(sub.subscribe.emitted(), 2u);
  // Latency (simulated time): 0 for the origin-less sample, 1 ms for the other; none of 7 s.
  const LatencySummary latency = sub.subscribe.metrics().latency_ns.Summarize();
  EXPECT_EQ(latency.count, 2u);
  EXPECT_LT(latency.max_ns, 2'000'000u);
}

}  // namespace
}  // namespace vtp::io
