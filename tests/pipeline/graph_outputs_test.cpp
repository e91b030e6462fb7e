/// @file
/// The graph file's `publish:` and `record:` sections (docs/runtime.md) and `clock: replay`:
/// each publish entry becomes a DdsPublish stage and the record section one Record
/// stage, whose input types the loader infers from the ports they read. The stages here
/// stand in for the real DdsPublish and Record (stages/io) with the same parameter
/// shape, so the loader's rules are tested without DDS or files.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "pipeline/graph.h"
#include "stages/dds/publish_section.h"
#include "stages/record/record_section.h"
#include "tests/testing/test_stages.h"

namespace vtp {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::Tick;

/// An input port of the payload named `type` ("Tick" or "Other").
std::unique_ptr<InputPortBase> MakeTypedInput(Stage& owner, const std::string& name,
                                              const std::string& type) {
  if (type == "Other") return std::make_unique<InputPort<testing::Other>>(owner, name);
  return std::make_unique<InputPort<Tick>>(owner, name);
}

void CheckKnownType(const std::string& type, const std::string& field, ParamCheck& c) {
  c.Require(type == "Tick" || type == "Other", field, type, "must be Tick or Other");
}

struct PublishParams {
  std::string topic = "t";
  std::string type = "Tick";
  std::string qos = "sensor";
  int domain_id = -1;
  template <class V>
  void Visit(V& v) {
    v("topic", topic, "DDS topic");
    v("type", type, "payload type of `in`");
    v("qos", qos, "QoS profile");
    v("domain_id", domain_id, "DDS domain");
  }
  void Check(ParamCheck& c) const { CheckKnownType(type, "type", c); }
};

class FakePublish final : public StageOf<FakePublish> {
 public:
  using Params = PublishParams;
  static constexpr std::string_view kKind = "DdsPublish";
  static constexpr std::string_view kDoc = "stands in for DdsPublish";
  static constexpr bool kDynamicPorts = true;
  explicit FakePublish(const Params& p) : params(p), in_(MakeTypedInput(*this, "in", p.type)) {}
  void Process() override {}
  Params params;

 private:
  std::unique_ptr<InputPortBase> in_;
};

struct RecordParams {
  std::string path = "out.vtlog";
  std::vector<std::string> streams;
  std::vector<std::string> types;
  template <class V>
  void Visit(V& v) {
    v("path", path, "file to write");
    v("streams", streams, "stage.port of each stream");
    v("types", types, "payload type of each stream");
  }
  void Check(ParamCheck& c) const {
    c.Require(streams.size() == types.size(), "types", types.size(), "one type per stream");
    for (const std::string& t : types) CheckKnownType(t, "types", c);
  }
};

class FakeRecord final : public StageOf<FakeRecord> {
 public:
  using Params = RecordParams;
  static constexpr std::string_view kKind = "Record";
  static constexpr std::string_view kDoc = "stands in for Record";
  static constexpr bool kDynamicPorts = true;
  explicit FakeRecord(const Params& p) : params(p) {
    for (std::size_t i = 0; i < p.streams.size(); ++i) {
      inputs_.push_back(MakeTypedInput(*this, p.streams[i], p.types[i]));
    }
  }
  void Process() override {}
  Params params;

 private:
  std::vector<std::unique_ptr<InputPortBase>> inputs_;
};

/// Emits Tick on `ticks` and Other on `others`.
class TwoOutputs final : public StageOf<TwoOutputs> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "TwoOutputs";
  static constexpr std::string_view kDoc = "a source with a Tick and an Other output";
  explicit TwoOutputs(const Params&) {}
  std::int64_t period_ns() const override { return 1'000'000; }
  void Process() override {}
  OutputPort<Tick> ticks{*this, "ticks"};
  OutputPort<testing::Other> others{*this, "others"};
};

const Catalog& OutputsCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<TwoOutputs>();
    c.Add<FakePublish>();
    c.Add<FakeRecord>();
    // The sections the DDS and record stage libraries register (builtin_catalog.cpp);
    // they expand into the kinds DdsPublish and Record, faked above.
    c.AddSection(io::PublishSection());
    c.AddSection(RecordSection());
    return c;
  }();
  return catalog;
}

std::vector<Diagnostic> Problems(const std::string& text) {
  try {
    Graph::FromText(text, "g.yaml", OutputsCatalog());
  } catch (const GraphError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "the graph loaded, but it should have been rejected:\n" << text;
  return {};
}

std::string Dump(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) out += d.ToString() + "\n";
  return out;
}

TEST(GraphOutputsTest, PublishEntryBecomesADdsPublishStageOfTheSourcePortsType) {
  const auto graph = Graph::FromText(R"yaml(name: t
stages:
  src: {kind: TwoOutputs}
publish:
  - {from: src.ticks, topic: vtp/ticks, qos: state}
  - {from: src.others, topic: vtp/others, domain: 7}
)yaml",
                                     "g.yaml", OutputsCatalog());
  auto* ticks = dynamic_cast<FakePublish*>(graph->FindStage("publish:vtp/ticks"));
  auto* others = dynamic_cast<FakePublish*>(graph->FindStage("publish:vtp/others"));
  ASSERT_NE(ticks, nullptr);
  ASSERT_NE(others, nullptr);
  EXPECT_EQ(ticks->params.type, "Tick");
  EXPECT_EQ(ticks->params.topic, "vtp/ticks");
  EXPECT_EQ(ticks->params.qos, "state");
  EXPECT_EQ(others->params.type, "Other");
  EXPECT_EQ(others->params.domain_id, 7);  // `domain` is DdsPublish's domain_id
  ASSERT_EQ(graph->edges().size(), 2u);
  EXPECT_EQ(graph->edges()[0]->overflow(), Overflow::kDropOldest);  // never stall the sensor
  // Publishers run in their own parked group unless the entry names one.
  EXPECT_EQ(graph->config().FindStage("publish:vtp/ticks")->group, "dds");
  ASSERT_NE(graph->config().FindGroup("dds"), nullptr);
  EXPECT_EQ(graph->config().FindGroup("dds")->wait, WaitStrategy::kPark);
}

TEST(GraphOutputsTest, PublishEntryErrorsNameTheirLine) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: TwoOutputs}
publish:
  - {from: src.ticks}
  - {from: src.nope, topic: a}
  - {from: src.ticks, topic: b, colour: red}
  - {from: src.ticks, topic: b}
)yaml");
  // In file order (the loader sorts by position), whichever check found each.
  ASSERT_EQ(diagnostics.size(), 4u) << Dump(diagnostics);
  EXPECT_EQ(diagnostics[0].line, 5);
  EXPECT_THAT(diagnostics[0].message, HasSubstr("needs a 'topic'"));
  EXPECT_EQ(diagnostics[1].line, 6);
  EXPECT_THAT(diagnostics[1].message, HasSubstr("unknown port 'src.nope'"));
  EXPECT_EQ(diagnostics[2].line, 7);
  EXPECT_THAT(diagnostics[2].message, HasSubstr("colour"));
  EXPECT_EQ(diagnostics[2].stage, "publish:b");
  EXPECT_EQ(diagnostics[3].line, 8);
  EXPECT_THAT(diagnostics[3].message, HasSubstr("topic 'b' is published twice"));
}

TEST(GraphOutputsTest, RecordSectionMakesOneLosslessInputPerStream) {
  const auto graph = Graph::FromText(R"yaml(name: t
stages:
  src: {kind: TwoOutputs}
record:
  path: run.vtlog
  streams: [src.ticks, src.others]
)yaml",
                                     "g.yaml", OutputsCatalog());
  auto* record = dynamic_cast<FakeRecord*>(graph->FindStage("record"));
  ASSERT_NE(record, nullptr);
  EXPECT_EQ(record->params.path, "run.vtlog");
  EXPECT_THAT(record->params.streams, ElementsAre("src.ticks", "src.others"));
  EXPECT_THAT(record->params.types, ElementsAre("Tick", "Other"));
  ASSERT_EQ(record->inputs().size(), 2u);
  EXPECT_EQ(record->inputs()[0]->name(), "src.ticks");
  EXPECT_EQ(record->inputs()[1]->type_name(), "Other");
  for (const auto& edge : graph->edges()) EXPECT_EQ(edge->overflow(), Overflow::kBlock);
  EXPECT_EQ(graph->config().FindStage("record")->group, "record");
}

TEST(GraphOutputsTest, RecordSectionErrors) {
  auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: TwoOutputs}
record:
  path: run.vtlog
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_THAT(diagnostics[0].message, HasSubstr("needs 'streams'"));
  diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: TwoOutputs}
record:
  path: run.vtlog
  streams: [src.ticks, gone.out, src]
  overflow: sometimes
)yaml");
  ASSERT_EQ(diagnostics.size(), 3u) << Dump(diagnostics);
  EXPECT_THAT(Dump(diagnostics), HasSubstr("g.yaml:7:13"));  // the overflow policy
  EXPECT_THAT(Dump(diagnostics), HasSubstr("unknown stage 'gone'"));
  EXPECT_THAT(Dump(diagnostics), HasSubstr("must be stage.port, got 'src'"));
}

TEST(GraphOutputsTest, ClockReplayParses) {
  const auto graph = Graph::FromText(R"yaml(name: t
clock: replay
stages:
  src: {kind: TwoOutputs}
)yaml",
                                     "g.yaml", OutputsCatalog());
  EXPECT_EQ(graph->clock_mode(), ClockMode::kReplay);
  EXPECT_EQ(ClockModeName(graph->clock_mode()), "replay");
}

TEST(GraphOutputsTest, ListParametersReadSequencesAndRejectMaps) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: TwoOutputs}
  rec:
    kind: Record
    params: {streams: {a: 1}}
)yaml");
  ASSERT_FALSE(diagnostics.empty());
  EXPECT_THAT(diagnostics[0].message, HasSubstr("expects a list of a string"));
  EXPECT_EQ(diagnostics[0].line, 6);
}

}  // namespace
}  // namespace vtp
