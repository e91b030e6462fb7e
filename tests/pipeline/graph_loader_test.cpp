/// @file
/// The graph loader (docs/runtime.md): one test per rule, each checking the message, where it
/// points (line and column of the offending text) and the stage it names. Graph texts
/// start on the line after `R"yaml(`, so line 1 is the first line of each literal.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "pipeline/graph.h"
#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "stages/builtin_catalog.h"
#include "tests/testing/test_stages.h"

namespace vtp {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::TestCatalog;
using testing::Tick;

constexpr char kFile[] = "test.yaml";

/// A stage with a parameter that has no default, for the missing-required rule.
struct PathSourceParams {
  std::string path;
  double rate_hz = 10;
  template <class V>
  void Visit(V& v) {
    v("path", path, "file to read", kRequired);
    v("rate_hz", rate_hz, "reads per second");
  }
  void Validate() const {}
};

class PathSource final : public StageOf<PathSource> {
 public:
  using Params = PathSourceParams;
  static constexpr std::string_view kKind = "PathSource";
  static constexpr std::string_view kDoc = "a source that must be given a path";
  explicit PathSource(const Params& p) : path_(p.path) {}
  std::int64_t period_ns() const override { return 0; }
  void Process() override {}
  const std::string& path() const { return path_; }
  OutputPort<Tick> out{*this, "out"};

 private:
  std::string path_;
};

/// An input and an output that share a name, as a tracking stage's `contacts` in and out.
class Relay final : public StageOf<Relay> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "Relay";
  static constexpr std::string_view kDoc = "forwards ticks; in and out are both named 'ticks'";
  explicit Relay(const Params&) {}
  void Process() override {}
  InputPort<Tick> in{*this, "ticks"};
  OutputPort<Tick> out{*this, "ticks"};
};

const Catalog& PathCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<PathSource>();
    c.Add<Relay>();
    c.Add<testing::CollectSink>();
    return c;
  }();
  return catalog;
}

/// Every diagnostic, one per line, for failure messages.
std::string Dump(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) out += "  " + d.ToString() + "\n";
  return out.empty() ? "  (none)\n" : out;
}

/// Loads `text` expecting a GraphError; returns its diagnostics (empty, with a test
/// failure, when the graph loaded).
std::vector<Diagnostic> Problems(const std::string& text, const Catalog& catalog = TestCatalog(),
                                 const std::vector<std::string>& overrides = {}) {
  try {
    Graph::FromText(text, kFile, catalog, overrides);
  } catch (const GraphError& e) {
    EXPECT_FALSE(e.diagnostics().empty()) << "a GraphError with no diagnostics";
    return e.diagnostics();
  }
  ADD_FAILURE() << "the graph loaded, but it should have been rejected:\n" << text;
  return {};
}

/// Loads `text` expecting success; nullptr (with a test failure listing every
/// diagnostic) when it is rejected.
std::unique_ptr<Graph> Loads(const std::string& text, const Catalog& catalog = TestCatalog(),
                             const std::vector<std::string>& overrides = {}) {
  try {
    return Graph::FromText(text, kFile, catalog, overrides);
  } catch (const GraphError& e) {
    ADD_FAILURE() << "the graph was rejected:\n" << Dump(e.diagnostics());
  }
  return nullptr;
}

/// The first diagnostic whose message contains `text`, or nullptr.
const Diagnostic* Find(const std::vector<Diagnostic>& diagnostics, std::string_view text) {
  for (const Diagnostic& d : diagnostics) {
    if (d.message.find(text) != std::string::npos) return &d;
  }
  return nullptr;
}

/// How many diagnostics contain `text`.
int Count(const std::vector<Diagnostic>& diagnostics, std::string_view text) {
  return static_cast<int>(std::count_if(diagnostics.begin(), diagnostics.end(), [&](const auto& d) {
    return d.message.find(text) != std::string::npos;
  }));
}

// ---------------------------------------------------------------------------------------
// Stages and parameters.

TEST(GraphLoaderTest, UnknownStageKindSuggestsTheClosestKind) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSorce}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("unknown stage kind 'CounterSorce'"));
  EXPECT_THAT(d.message, HasSubstr("did you mean 'CounterSource'?"));
  EXPECT_EQ(d.file, kFile);
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 15);
  EXPECT_EQ(d.stage, "src");
}

TEST(GraphLoaderTest, UnknownStageKindFarFromAnyKindHasNoHint) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: Zqxwvjk}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_THAT(diagnostics[0].message, HasSubstr("unknown stage kind 'Zqxwvjk'"));
  EXPECT_THAT(diagnostics[0].message, ::testing::Not(HasSubstr("did you mean")));
}

TEST(GraphLoaderTest, UnknownParameter) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src:
    kind: CounterSource
    params:
      rate_hz: 10
      rat: 5
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("unknown parameter 'rat'"));
  EXPECT_THAT(d.message, HasSubstr("rate_hz, count, start"));
  EXPECT_EQ(d.line, 7);
  EXPECT_EQ(d.column, 7);
  EXPECT_EQ(d.stage, "src");
}

TEST(GraphLoaderTest, MissingRequiredParameterInAParamsMap) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  reader:
    kind: PathSource
    params: {rate_hz: 5}
)yaml",
                                    PathCatalog());
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("missing required parameter 'path'"));
  EXPECT_THAT(d.message, HasSubstr("file to read"));
  EXPECT_EQ(d.line, 5);
  EXPECT_EQ(d.column, 13);  // the params map
  EXPECT_EQ(d.stage, "reader");
}

TEST(GraphLoaderTest, MissingRequiredParameterWithNoParamsAtAll) {
  // No `params:` key at all: the required parameter is just as missing, and the stage
  // is the only place to point at.
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  reader: {kind: PathSource}
)yaml",
                                    PathCatalog());
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("missing required parameter 'path'"));
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 3);
  EXPECT_EQ(d.stage, "reader");
}

TEST(GraphLoaderTest, MissingRequiredParameterWithEmptyParams) {
  // `params:` with nothing after it is null, which must not excuse a required parameter.
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  reader:
    kind: PathSource
    params:
)yaml",
                                    PathCatalog());
  ASSERT_EQ(Count(diagnostics, "missing required parameter 'path'"), 1) << Dump(diagnostics);
  EXPECT_EQ(Find(diagnostics, "missing required")->stage, "reader");
}

TEST(GraphLoaderTest, RequiredParameterGiven) {
  const auto graph = Loads(R"yaml(name: t
stages:
  reader: {kind: PathSource, params: {path: data/ticks.bin}}
)yaml",
                           PathCatalog());
  ASSERT_NE(graph, nullptr);
  const auto* reader = dynamic_cast<const PathSource*>(graph->FindStage("reader"));
  ASSERT_NE(reader, nullptr);
  EXPECT_EQ(reader->path(), "data/ticks.bin");
}

TEST(GraphLoaderTest, MistypedParameterStringForInteger) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource, params: {count: ten}}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("parameter 'count' expects an integer, got 'ten'"));
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 46);
  EXPECT_EQ(d.stage, "src");
}

TEST(GraphLoaderTest, MistypedParameterFractionForInteger) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource, params: {count: 1.5}}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("parameter 'count' expects an integer, got '1.5'"));
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 46);
  EXPECT_EQ(d.stage, "src");
}

TEST(GraphLoaderTest, MistypedParameterTextForDouble) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource, params: {rate_hz: abc}}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("parameter 'rate_hz' expects a number, got 'abc'"));
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 48);
  EXPECT_EQ(d.stage, "src");
}

TEST(GraphLoaderTest, MistypedParameterMapForScalar) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src:
    kind: CounterSource
    params:
      count: {value: 3}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("parameter 'count' expects an integer, got a map"));
  EXPECT_EQ(d.line, 6);
  EXPECT_EQ(d.column, 14);
  EXPECT_EQ(d.stage, "src");
}

TEST(GraphLoaderTest, ValueOutOfRangePointsAtTheValue) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src:
    kind: CounterSource
    params:
      count: 3
      rate_hz: -1
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("rate_hz = -1: must be finite and >= 0 Hz"));
  EXPECT_EQ(d.line, 7);
  EXPECT_EQ(d.column, 16);
  EXPECT_EQ(d.stage, "src");
}

TEST(GraphLoaderTest, DuplicateStageName) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
  src: {kind: CounterSource}
connections:
  - {from: src.out, to: sink.in}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("duplicate stage name (first defined at line 3)"));
  EXPECT_EQ(d.line, 5);
  EXPECT_EQ(d.column, 3);
  EXPECT_EQ(d.stage, "src");
}

TEST(GraphLoaderTest, UnknownGroup) {
  const auto diagnostics = Problems(R"yaml(name: t
groups:
  io: {wait: park}
stages:
  src: {kind: CounterSource, group: gpu}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("unknown group 'gpu'"));
  EXPECT_THAT(d.message, HasSubstr("(groups: io, main)"));
  EXPECT_EQ(d.line, 5);
  EXPECT_EQ(d.column, 37);
  EXPECT_EQ(d.stage, "src");
}

// ---------------------------------------------------------------------------------------
// Connections.

TEST(GraphLoaderTest, UnknownPortOnTheFromSide) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.output, to: sink.in}
)yaml");
  const Diagnostic* d = Find(diagnostics, "unknown port 'src.output'");
  ASSERT_NE(d, nullptr) << Dump(diagnostics);
  EXPECT_THAT(d->message, HasSubstr("CounterSource outputs: out"));
  EXPECT_EQ(d->line, 6);
  EXPECT_EQ(d->column, 12);
}

TEST(GraphLoaderTest, UnknownPortOnTheToSide) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.input}
)yaml");
  const Diagnostic* d = Find(diagnostics, "unknown port 'sink.input'");
  ASSERT_NE(d, nullptr) << Dump(diagnostics);
  EXPECT_THAT(d->message, HasSubstr("CollectSink inputs: in"));
  EXPECT_EQ(d->line, 6);
  EXPECT_EQ(d->column, 25);
}

TEST(GraphLoaderTest, UnknownStageInAConnection) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  sink: {kind: CollectSink}
connections:
  - {from: scr.out, to: sink.in}
)yaml");
  const Diagnostic* d = Find(diagnostics, "unknown stage 'scr' in 'scr.out'");
  ASSERT_NE(d, nullptr) << Dump(diagnostics);
  EXPECT_EQ(d->line, 5);
  EXPECT_EQ(d->column, 12);
}

TEST(GraphLoaderTest, InputUsedAsFrom) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  p: {kind: Pass}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: p.in}
  - {from: p.in, to: sink.in}
)yaml");
  const Diagnostic* d = Find(diagnostics, "'p.in' is not an output");
  ASSERT_NE(d, nullptr) << Dump(diagnostics);
  EXPECT_THAT(d->message, HasSubstr("Pass outputs: out"));
  EXPECT_EQ(d->line, 8);
  EXPECT_EQ(d->column, 12);
}

TEST(GraphLoaderTest, OutputUsedAsTo) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  p: {kind: Pass}
connections:
  - {from: src.out, to: p.in}
  - {from: p.out, to: src.out}
)yaml");
  const Diagnostic* d = Find(diagnostics, "'src.out' is not an input");
  ASSERT_NE(d, nullptr) << Dump(diagnostics);
  EXPECT_THAT(d->message, HasSubstr("CounterSource inputs: none"));
  EXPECT_EQ(d->line, 7);
  EXPECT_EQ(d->column, 23);
}

TEST(GraphLoaderTest, PortTypeMismatch) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  other: {kind: OtherSink}
connections:
  - {from: src.out, to: other.in}
)yaml");
  const Diagnostic* d = Find(diagnostics, "port types differ");
  ASSERT_NE(d, nullptr) << Dump(diagnostics);
  EXPECT_THAT(d->message, HasSubstr("'src.out' emits Tick but 'other.in' takes Other"));
  EXPECT_EQ(d->line, 6);
  EXPECT_EQ(d->column, 5);
}

TEST(GraphLoaderTest, InputNotConnected) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  p: {kind: Pass}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("input 'in' (Tick) is not connected, and it is not optional"));
  EXPECT_EQ(d.line, 4);
  EXPECT_EQ(d.column, 3);
  EXPECT_EQ(d.stage, "p");
}

TEST(GraphLoaderTest, OptionalInputMayStayUnconnected) {
  const auto graph = Loads(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  hold: {kind: SampleAndHold}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: hold.fast}
  - {from: hold.out, to: sink.in}
)yaml");
  ASSERT_NE(graph, nullptr);
  EXPECT_EQ(graph->edges().size(), 2u);
}

TEST(GraphLoaderTest, InputConnectedTwice) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  a: {kind: CounterSource}
  b: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: a.out, to: sink.in}
  - {from: b.out, to: sink.in}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("input 'sink.in' is connected twice (first at line 7)"));
  EXPECT_EQ(d.line, 8);
  EXPECT_EQ(d.column, 5);
}

TEST(GraphLoaderTest, CycleWithoutLatestInputIsRejected) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  a: {kind: Pass}
  b: {kind: Pass}
connections:
  - {from: a.out, to: b.in}
  - {from: b.out, to: a.in}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("cycle without a latest input: a -> b -> a"));
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 3);
  EXPECT_EQ(d.stage, "a");
}

TEST(GraphLoaderTest, SelfLoopIsRejected) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  a: {kind: Pass}
connections:
  - {from: a.out, to: a.in}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_THAT(diagnostics[0].message, HasSubstr("cycle without a latest input: a -> a"));
  EXPECT_EQ(diagnostics[0].stage, "a");
}

TEST(GraphLoaderTest, CycleClosedThroughALatestInputIsAccepted) {
  const auto graph = Loads(R"yaml(name: t
stages:
  p: {kind: Pass}
  hold: {kind: SampleAndHold}
  src: {kind: CounterSource}
connections:
  - {from: src.out, to: hold.fast}
  - {from: hold.out, to: p.in}
  - {from: p.out, to: hold.slow}
)yaml");
  ASSERT_NE(graph, nullptr);
  // The feedback edge does not order: the plant (p) runs after the fusion stage.
  std::vector<std::string> order;
  for (const Stage* s : graph->stages()) order.push_back(s->name());
  EXPECT_EQ(order, (std::vector<std::string>{"src", "hold", "p"}));
  // A latest input defaults to keeping the newest message.
  const auto& edges = graph->edges();
  const auto feedback = std::find_if(edges.begin(), edges.end(),
                                     [](const auto& e) { return e->name() == "p.out->hold.slow"; });
  ASSERT_NE(feedback, edges.end());
  EXPECT_EQ((*feedback)->overflow(), Overflow::kDropOldest);
}

TEST(GraphLoaderTest, CapacityNotAPowerOfTwo) {
  for (const std::string capacity : {"3", "0", "100", "1"}) {
    SCOPED_TRACE("capacity: " + capacity);
    const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in, capacity: )yaml" +
                                      capacity + "}\n");
    const Diagnostic* d = Find(diagnostics, "capacity must be a power of two from 2 to 16777216");
    ASSERT_NE(d, nullptr) << Dump(diagnostics);
    EXPECT_THAT(d->message, HasSubstr("got '" + capacity + "'"));
    EXPECT_EQ(d->line, 6);
    EXPECT_EQ(d->column, 44);
  }
}

TEST(GraphLoaderTest, CapacityNotAnInteger) {
  for (const std::string capacity : {"6.4", "lots", "[64]"}) {
    SCOPED_TRACE("capacity: " + capacity);
    const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in, capacity: )yaml" +
                                      capacity + "}\n");
    const Diagnostic* d = Find(diagnostics, "capacity must be a power of two");
    ASSERT_NE(d, nullptr) << Dump(diagnostics);
    EXPECT_EQ(d->line, 6);
    EXPECT_EQ(d->column, 44);
  }
}

TEST(GraphLoaderTest, ValidCapacityReachesTheEdge) {
  const auto graph = Loads(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in, capacity: 1024}
)yaml");
  ASSERT_NE(graph, nullptr);
  ASSERT_EQ(graph->edges().size(), 1u);
  EXPECT_EQ(graph->edges()[0]->capacity(), 1024u);
  EXPECT_EQ(graph->edges()[0]->overflow(), Overflow::kBlock);  // the queue default
}

TEST(GraphLoaderTest, BadEdgeSettingDoesNotAlsoReportTheInputUnconnected) {
  // The connection names a real output and a real input; only its capacity or overflow
  // is wrong. That is one problem, not two: the input is connected in the file.
  for (const std::string setting : {"capacity: 3", "overflow: drop_all"}) {
    SCOPED_TRACE(setting);
    const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in, )yaml" +
                                      setting + "}\n");
    EXPECT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
    EXPECT_EQ(Count(diagnostics, "is not connected"), 0) << Dump(diagnostics);
  }
}

TEST(GraphLoaderTest, UnknownOverflowPolicy) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in, overflow: drop_all}
)yaml");
  const Diagnostic* d = Find(diagnostics, "unknown overflow policy 'drop_all'");
  ASSERT_NE(d, nullptr) << Dump(diagnostics);
  EXPECT_THAT(d->message, HasSubstr("(allowed: block, drop_oldest, drop_newest)"));
  EXPECT_EQ(d->line, 6);
  EXPECT_EQ(d->column, 44);
}

TEST(GraphLoaderTest, LatestInputWithBlockingOverflowIsRejected) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  fast: {kind: CounterSource}
  slow: {kind: CounterSource}
  hold: {kind: SampleAndHold}
connections:
  - {from: fast.out, to: hold.fast}
  - {from: slow.out, to: hold.slow, overflow: block}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("'hold.slow' is a latest input"));
  EXPECT_THAT(d.message, HasSubstr("overflow must be drop_oldest or drop_newest"));
  EXPECT_EQ(d.line, 8);
  EXPECT_EQ(d.column, 5);
}

TEST(GraphLoaderTest, LatestInputWithDroppingOverflowIsAccepted) {
  const auto graph = Loads(R"yaml(name: t
stages:
  fast: {kind: CounterSource}
  slow: {kind: CounterSource}
  hold: {kind: SampleAndHold}
connections:
  - {from: fast.out, to: hold.fast}
  - {from: slow.out, to: hold.slow, overflow: drop_newest}
)yaml");
  ASSERT_NE(graph, nullptr);
  ASSERT_EQ(graph->edges().size(), 2u);
  EXPECT_EQ(graph->edges()[1]->overflow(), Overflow::kDropNewest);
}

// ---------------------------------------------------------------------------------------
// The file's structure.

TEST(GraphLoaderTest, UnknownTopLevelKey) {
  const auto diagnostics = Problems(R"yaml(name: t
threads: 4
stages:
  src: {kind: CounterSource}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("unknown key 'threads' in the graph"));
  EXPECT_THAT(d.message, HasSubstr("allowed: name, clock, groups, stages, connections"));
  EXPECT_EQ(d.line, 2);
  EXPECT_EQ(d.column, 1);
  EXPECT_EQ(d.stage, "");
}

TEST(GraphLoaderTest, UnknownClock) {
  const auto diagnostics = Problems(R"yaml(name: t
clock: wallclock
stages:
  src: {kind: CounterSource}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("unknown clock 'wallclock' (allowed: realtime, simulated"));
  EXPECT_EQ(d.line, 2);
  EXPECT_EQ(d.column, 8);
}

TEST(GraphLoaderTest, BadWaitStrategy) {
  const auto diagnostics = Problems(R"yaml(name: t
groups:
  io: {cpu: 0, wait: sleep}
stages:
  src: {kind: CounterSource, group: io}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("group 'io': unknown wait strategy 'sleep'"));
  EXPECT_THAT(d.message, HasSubstr("(allowed: spin, spin_then_park, park)"));
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 22);
}

TEST(GraphLoaderTest, YamlSyntaxErrorReportsItsLine) {
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink]
connections:
  - {from: src.out, to: sink.in}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, StartsWith("YAML syntax error: "));
  EXPECT_EQ(d.file, kFile);
  EXPECT_EQ(d.line, 4);
  EXPECT_EQ(d.column, 27);
}

// ---------------------------------------------------------------------------------------
// --set overrides.

constexpr char kCounterGraph[] = R"yaml(name: t
stages:
  src: {kind: CounterSource, params: {rate_hz: 1000}}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in}
)yaml";

TEST(GraphLoaderTest, SetOverrideChangesAParameter) {
  const auto plain = Loads(kCounterGraph);
  ASSERT_NE(plain, nullptr);
  EXPECT_EQ(plain->FindStage("src")->period_ns(), 1'000'000);

  const auto overridden = Loads(kCounterGraph, TestCatalog(), {"src.rate_hz=100"});
  ASSERT_NE(overridden, nullptr);
  EXPECT_EQ(overridden->FindStage("src")->period_ns(), 10'000'000);
}

// --set clock=... runs a graph under another clock (e.g. a simulated experiment live).
TEST(GraphLoaderTest, SetOverrideChangesTheClock) {
  const auto live = Loads(kCounterGraph, TestCatalog(), {"clock=simulated"});
  ASSERT_NE(live, nullptr);
  EXPECT_EQ(live->clock_mode(), ClockMode::kSimulated);
  const auto back = Loads(kCounterGraph, TestCatalog(), {"clock=simulated", "clock=realtime"});
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(back->clock_mode(), ClockMode::kRealtime);
  const auto diagnostics = Problems(kCounterGraph, TestCatalog(), {"clock=sundial"});
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_THAT(diagnostics[0].message, HasSubstr("unknown clock 'sundial'"));
}

TEST(GraphLoaderTest, SetOverrideAddsAParameterTheFileOmits) {
  const auto graph = Loads(R"yaml(name: t
stages:
  reader: {kind: PathSource}
)yaml",
                           PathCatalog(), {"reader.path=runs/a.bin"});
  ASSERT_NE(graph, nullptr);
  const auto* reader = dynamic_cast<const PathSource*>(graph->FindStage("reader"));
  ASSERT_NE(reader, nullptr);
  EXPECT_EQ(reader->path(), "runs/a.bin");
}

TEST(GraphLoaderTest, SetOverrideValueIsValidated) {
  const auto diagnostics = Problems(kCounterGraph, TestCatalog(), {"src.rate_hz=-1"});
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("rate_hz = -1: must be finite and >= 0 Hz"));
  EXPECT_EQ(d.stage, "src");
  // The bad value came from the command line, not from line 1 of the file.
  EXPECT_EQ(d.line, 0) << d.ToString();
  EXPECT_THAT(d.ToString(), HasSubstr("--set")) << d.ToString();
}

TEST(GraphLoaderTest, SetOverrideOfAnUnknownParameterNamesTheOverride) {
  const auto diagnostics = Problems(kCounterGraph, TestCatalog(), {"src.rate=5"});
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("unknown parameter 'rate'"));
  EXPECT_EQ(d.stage, "src");
  EXPECT_THAT(d.ToString(), HasSubstr("--set")) << d.ToString();
}

TEST(GraphLoaderTest, SetOverrideOfAnUnknownStage) {
  const auto diagnostics = Problems(kCounterGraph, TestCatalog(), {"scr.rate_hz=5"});
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  const Diagnostic& d = diagnostics[0];
  EXPECT_THAT(d.message, HasSubstr("unknown stage 'scr'"));
  EXPECT_EQ(d.file, "--set scr.rate_hz=5");
  EXPECT_EQ(d.line, 0);
}

TEST(GraphLoaderTest, MalformedSetOverride) {
  for (const std::string o : {"src.rate_hz", "rate_hz=5", ".rate_hz=5", "src.=5", "src=a.b"}) {
    SCOPED_TRACE("--set " + o);
    const auto diagnostics = Problems(kCounterGraph, TestCatalog(), {o});
    ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
    EXPECT_THAT(diagnostics[0].message, HasSubstr("expected --set stage.param=value"));
    EXPECT_EQ(diagnostics[0].file, "--set " + o);
    EXPECT_EQ(diagnostics[0].line, 0);
  }
}

TEST(GraphLoaderTest, SetOverrideWithoutAValueIsRejected) {
  // `--set src.rate_hz=` says nothing about the value; silently keeping the file's value
  // would hide a typo on the command line.
  const auto diagnostics = Problems(kCounterGraph, TestCatalog(), {"src.rate_hz="});
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_EQ(diagnostics[0].file, "--set src.rate_hz=");
  EXPECT_EQ(diagnostics[0].line, 0);
}

TEST(GraphLoaderTest, SetOverrideValueThatIsNotYaml) {
  const auto diagnostics = Problems(kCounterGraph, TestCatalog(), {"src.rate_hz=[1"});
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_THAT(diagnostics[0].message, HasSubstr("value is not YAML"));
  EXPECT_EQ(diagnostics[0].file, "--set src.rate_hz=[1");
}

// ---------------------------------------------------------------------------------------
// The whole loader.

TEST(GraphLoaderTest, ReportsEveryProblemAtOnce) {
  const auto diagnostics = Problems(R"yaml(name: many
clock: wallclock
stages:
  src: {kind: CounterSource, params: {rate_hz: -1}}
  p: {kind: Pas}
  q: {kind: Pass, params: {ad: 1}}
  sink: {kind: CollectSink, group: gpu}
  lonely: {kind: CollectSink}
connections:
  - {from: src.out, to: q.in}
  - {from: q.out, to: sink.in}
  - {from: q.out, to: sink.in, capacity: 3}
  - {from: src.out, to: sink.in}
)yaml");
  struct Expected {
    std::string text;
    int line;
    std::string stage;
  };
  const std::vector<Expected> expected = {
      {"unknown clock 'wallclock'", 2, ""},
      {"rate_hz = -1: must be finite and >= 0 Hz", 4, "src"},
      {"unknown stage kind 'Pas' (did you mean 'Pass'?)", 5, "p"},
      {"unknown parameter 'ad'", 6, "q"},
      {"unknown group 'gpu'", 7, "sink"},
      {"input 'in' (Tick) is not connected", 8, "lonely"},
      {"capacity must be a power of two", 12, ""},
      // The connection with the bad capacity still connects sink.in (with the default
      // capacity), so both later connections to it are reported.
      {"input 'sink.in' is connected twice (first at line 11)", 12, "sink"},
  };
  EXPECT_EQ(diagnostics.size(), expected.size() + 1) << Dump(diagnostics);
  int twice = 0;
  for (const Diagnostic& d : diagnostics) {
    twice += d.message.find("connected twice") != std::string::npos;
  }
  EXPECT_EQ(twice, 2) << Dump(diagnostics);
  for (const Expected& e : expected) {
    const Diagnostic* d = Find(diagnostics, e.text);
    ASSERT_NE(d, nullptr) << "missing '" << e.text << "' in\n" << Dump(diagnostics);
    EXPECT_EQ(d->line, e.line) << d->ToString();
    EXPECT_EQ(d->stage, e.stage) << d->ToString();
  }
}

TEST(GraphLoaderTest, GraphErrorSummarisesEveryDiagnostic) {
  try {
    Graph::FromText("name: t\nclock: x\nstages:\n  a: {kind: Pass}\n", kFile, TestCatalog());
    FAIL() << "the graph loaded";
  } catch (const GraphError& e) {
    ASSERT_EQ(e.diagnostics().size(), 2u) << Dump(e.diagnostics());
    const std::string what = e.what();
    for (const Diagnostic& d : e.diagnostics()) EXPECT_THAT(what, HasSubstr(d.ToString()));
    EXPECT_THAT(what, HasSubstr("2 problems in the graph"));
  }
}

TEST(GraphLoaderTest, LoadsACorrectGraphInTopologicalOrderWithGroups) {
  const auto graph = Loads(R"yaml(name: ok
clock: simulated
groups:
  io: {cpu: 0, wait: spin}
  work: {wait: park}
stages:
  sink: {kind: CollectSink, group: io}
  b: {kind: Pass, group: work, params: {add: 2}}
  a: {kind: Pass, group: work}
  src: {kind: CounterSource, group: io, params: {rate_hz: 0, count: 10}}
connections:
  - {from: b.out, to: sink.in, capacity: 8, overflow: drop_newest}
  - {from: a.out, to: b.in}
  - {from: src.out, to: a.in}
)yaml");
  ASSERT_NE(graph, nullptr);
  EXPECT_EQ(graph->name(), "ok");
  EXPECT_EQ(graph->clock_mode(), ClockMode::kSimulated);

  std::vector<std::string> order;
  for (const Stage* s : graph->stages()) order.push_back(s->name());
  EXPECT_EQ(order, (std::vector<std::string>{"src", "a", "b", "sink"}));

  // Groups in file order; the implicit "main" group is empty, so it has no thread.
  const auto& groups = graph->groups();
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].config.name, "io");
  EXPECT_EQ(groups[0].config.cpu, 0);
  EXPECT_EQ(groups[0].config.wait, WaitStrategy::kSpin);
  EXPECT_EQ(groups[1].config.name, "work");
  EXPECT_EQ(groups[1].config.cpu, -1);
  EXPECT_EQ(groups[1].config.wait, WaitStrategy::kPark);
  std::vector<std::string> io, work;
  for (const Stage* s : groups[0].stages) io.push_back(s->name());
  for (const Stage* s : groups[1].stages) work.push_back(s->name());
  EXPECT_EQ(io, (std::vector<std::string>{"src", "sink"}));
  EXPECT_EQ(work, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(graph->GroupOf(graph->FindStage("src")), 0);
  EXPECT_EQ(graph->GroupOf(graph->FindStage("sink")), 0);
  EXPECT_EQ(graph->GroupOf(graph->FindStage("a")), 1);
  EXPECT_EQ(graph->GroupOf(graph->FindStage("b")), 1);

  for (const Stage* s : graph->stages()) {
    for (const InputPortBase* in : s->inputs()) EXPECT_TRUE(in->connected()) << s->name();
  }
  ASSERT_EQ(graph->edges().size(), 3u);
  const EdgeBase& first = *graph->edges()[0];
  EXPECT_EQ(first.name(), "b.out->sink.in");
  EXPECT_EQ(first.capacity(), 8u);
  EXPECT_EQ(first.overflow(), Overflow::kDropNewest);
  EXPECT_EQ(first.producer, graph->FindStage("b"));
  EXPECT_EQ(first.consumer, graph->FindStage("sink"));
  EXPECT_EQ(graph->edges()[1]->capacity(), 64u);  // the default
}

TEST(GraphLoaderTest, StagesWithoutAGroupGoToMain) {
  const auto graph = Loads(kCounterGraph);
  ASSERT_NE(graph, nullptr);
  ASSERT_EQ(graph->groups().size(), 1u);
  EXPECT_EQ(graph->groups()[0].config.name, kDefaultGroup);
  EXPECT_EQ(graph->groups()[0].stages.size(), 2u);
  EXPECT_EQ(graph->clock_mode(), ClockMode::kRealtime);
}

TEST(GraphLoaderTest, DiagnosticToStringFormat) {
  EXPECT_EQ((Diagnostic{"g.yaml", 3, 5, "x", "bad thing"}.ToString()),
            "g.yaml:3:5: stage 'x': bad thing");
  EXPECT_EQ((Diagnostic{"g.yaml", 3, 5, "", "bad thing"}.ToString()), "g.yaml:3:5: bad thing");
  EXPECT_EQ((Diagnostic{"g.yaml", 0, 0, "x", "bad thing"}.ToString()),
            "g.yaml: stage 'x': bad thing");

  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSorce}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_THAT(diagnostics[0].ToString(),
              StartsWith("test.yaml:3:15: stage 'src': unknown stage kind 'CounterSorce'"));
}

TEST(GraphLoaderTest, EveryShippedGraphValidates) {
  // The working directory is the project root (see gtest_discover_tests).
  int found = 0;
  for (const auto& entry : std::filesystem::directory_iterator("graphs")) {
    if (entry.path().extension() != ".yaml") continue;
    ++found;
    SCOPED_TRACE(entry.path().string());
    try {
      const auto graph = Graph::Load(entry.path().string(), BuiltinCatalog());
      ASSERT_NE(graph, nullptr);
      EXPECT_FALSE(graph->stages().empty());
    } catch (const GraphError& e) {
      ADD_FAILURE() << e.what();
    }
  }
  EXPECT_GE(found, 1) << "no graphs/*.yaml found; run from the project root";
}

TEST(GraphLoaderTest, MissingFileIsReported) {
  try {
    Graph::Load("graphs/does_not_exist.yaml", BuiltinCatalog());
    FAIL() << "a missing file loaded";
  } catch (const GraphError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].file, "graphs/does_not_exist.yaml");
    EXPECT_THAT(e.diagnostics()[0].message, HasSubstr("cannot open"));
  }
}

TEST(GraphLoaderTest, InputAndOutputMayShareAName) {
  const auto graph = Graph::FromText(R"yaml(name: t
stages:
  src: {kind: PathSource, params: {path: x}}
  relay: {kind: Relay}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: relay.ticks}
  - {from: relay.ticks, to: sink.in}
)yaml",
                                     "test.yaml", PathCatalog());
  ASSERT_EQ(graph->edges().size(), 2u);
  EXPECT_EQ(graph->edges()[0]->name(), "src.out->relay.ticks");
  EXPECT_EQ(graph->edges()[1]->name(), "relay.ticks->sink.in");
}

}  // namespace
}  // namespace vtp
