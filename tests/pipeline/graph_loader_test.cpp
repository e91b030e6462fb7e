/// @file
/// The graph loader (docs/runtime.md). Its rules are one table (kErrorCases): each row a
/// graph (or --set overrides) breaking one rule, and the diagnostic it must give: the
/// message, where it points (file, line and column of the offending text) and the stage
/// it names. Graph texts start on the line after `R"yaml(`, so line 1 is the first line
/// of each literal. Then the loader as a whole: every problem at once, in file order,
/// every broken parameter rule of a stage, and the sections stage libraries register.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "pipeline/graph.h"
#include "pipeline/graph_section.h"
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

constexpr char kCounterGraph[] = R"yaml(name: t
stages:
  src: {kind: CounterSource, params: {rate_hz: 1000}}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in}
)yaml";

/// Two stages and one connection with `setting` added to it (the value at line 6, col 44).
std::string EdgeWith(const std::string& setting) {
  return R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in, )yaml" +
         setting + "}\n";
}

/// One rule broken, and the diagnostic that must say so.
struct ErrorCase {
  std::string name;  ///< the test's name (GraphLoader/LoaderError.<name>)
  std::string text;  ///< the graph file
  std::vector<std::string> overrides = {};
  const Catalog& (*catalog)() = &TestCatalog;
  /// How many diagnostics the graph gives; 0: not checked (only that `message` is one).
  std::size_t count = 1;
  // The diagnostic: the one whose message contains message.front(), and only one may.
  std::vector<std::string> message;  ///< substrings of its message
  std::string file = kFile;          ///< "--set ..." for a problem in an override
  int line = 0;                      ///< 0 (and column 0): no place in the file
  int column = 0;
  std::string stage = "";                ///< the stage it names; "" for none
  bool message_starts = false;           ///< message.front() is where the message starts
  std::vector<std::string> absent = {};  ///< no diagnostic may contain these
};

std::ostream& operator<<(std::ostream& os, const ErrorCase& c) { return os << c.name; }

const std::vector<ErrorCase>& ErrorCases() {
  static const std::vector<ErrorCase> cases = [] {
    std::vector<ErrorCase> c = {
        // ---- stages and parameters -----------------------------------------------------
        {.name = "UnknownStageKindSuggestsTheClosestKind",
         .text = "name: t\nstages:\n  src: {kind: CounterSorce}\n",
         .message = {"unknown stage kind 'CounterSorce'", "did you mean 'CounterSource'?"},
         .line = 3,
         .column = 15,
         .stage = "src"},
        {.name = "UnknownStageKindFarFromAnyKindHasNoHint",
         .text = "name: t\nstages:\n  src: {kind: Zqxwvjk}\n",
         .message = {"unknown stage kind 'Zqxwvjk'"},
         .line = 3,
         .column = 15,
         .stage = "src",
         .absent = {"did you mean"}},
        {.name = "UnknownParameter",
         .text = R"yaml(name: t
stages:
  src:
    kind: CounterSource
    params:
      rate_hz: 10
      rat: 5
)yaml",
         .message = {"unknown parameter 'rat'", "rate_hz, count, start"},
         .line = 7,
         .column = 7,
         .stage = "src"},
        {.name = "MissingRequiredParameterInAParamsMap",
         .text = R"yaml(name: t
stages:
  reader:
    kind: PathSource
    params: {rate_hz: 5}
)yaml",
         .catalog = &PathCatalog,
         .message = {"missing required parameter 'path'", "file to read"},
         .line = 5,
         .column = 13,  // the params map
         .stage = "reader"},
        // No `params:` key at all: the required parameter is just as missing, and the
        // stage is the only place to point at.
        {.name = "MissingRequiredParameterWithNoParamsAtAll",
         .text = "name: t\nstages:\n  reader: {kind: PathSource}\n",
         .catalog = &PathCatalog,
         .message = {"missing required parameter 'path'"},
         .line = 3,
         .column = 3,
         .stage = "reader"},
        // `params:` with nothing after it is null, which must not excuse a required
        // parameter.
        {.name = "MissingRequiredParameterWithEmptyParams",
         .text = "name: t\nstages:\n  reader:\n    kind: PathSource\n    params:\n",
         .catalog = &PathCatalog,
         .message = {"missing required parameter 'path'"},
         .line = 3,  // the stage, as with no params: (was 6:1, past the end of the file)
         .column = 3,
         .stage = "reader"},
        {.name = "MistypedParameterStringForInteger",
         .text = "name: t\nstages:\n  src: {kind: CounterSource, params: {count: ten}}\n",
         .message = {"parameter 'count' expects an integer, got 'ten'"},
         .line = 3,
         .column = 46,
         .stage = "src"},
        {.name = "MistypedParameterFractionForInteger",
         .text = "name: t\nstages:\n  src: {kind: CounterSource, params: {count: 1.5}}\n",
         .message = {"parameter 'count' expects an integer, got '1.5'"},
         .line = 3,
         .column = 46,
         .stage = "src"},
        {.name = "MistypedParameterTextForDouble",
         .text = "name: t\nstages:\n  src: {kind: CounterSource, params: {rate_hz: abc}}\n",
         .message = {"parameter 'rate_hz' expects a number, got 'abc'"},
         .line = 3,
         .column = 48,
         .stage = "src"},
        {.name = "MistypedParameterMapForScalar",
         .text = R"yaml(name: t
stages:
  src:
    kind: CounterSource
    params:
      count: {value: 3}
)yaml",
         .message = {"parameter 'count' expects an integer, got a map"},
         .line = 6,
         .column = 14,
         .stage = "src"},
        {.name = "ValueOutOfRangePointsAtTheValue",
         .text = R"yaml(name: t
stages:
  src:
    kind: CounterSource
    params:
      count: 3
      rate_hz: -1
)yaml",
         .message = {"rate_hz = -1: must be finite and >= 0 Hz"},
         .line = 7,
         .column = 16,
         .stage = "src"},
        {.name = "DuplicateStageName",
         .text = R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
  src: {kind: CounterSource}
connections:
  - {from: src.out, to: sink.in}
)yaml",
         .message = {"duplicate stage name (first defined at line 3)"},
         .line = 5,
         .column = 3,
         .stage = "src"},
        {.name = "UnknownGroup",
         .text = R"yaml(name: t
groups:
  io: {wait: park}
stages:
  src: {kind: CounterSource, group: gpu}
)yaml",
         .message = {"unknown group 'gpu'", "(groups: io, main)"},
         .line = 5,
         .column = 37,
         .stage = "src"},
        // ---- connections ---------------------------------------------------------------
        {.name = "UnknownPortOnTheFromSide",
         .text = R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.output, to: sink.in}
)yaml",
         .count = 1,
         .message = {"unknown port 'src.output'", "CounterSource outputs: out"},
         .line = 6,
         .column = 12,
         .stage = "src"},
        // Two problems: the misnamed port, and sink.in (the port meant) unconnected.
        {.name = "UnknownPortOnTheToSide",
         .text = R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.input}
)yaml",
         .count = 2,
         .message = {"unknown port 'sink.input'", "CollectSink inputs: in"},
         .line = 6,
         .column = 25,
         .stage = "sink"},
        {.name = "UnknownStageInAConnection",
         .text = R"yaml(name: t
stages:
  sink: {kind: CollectSink}
connections:
  - {from: scr.out, to: sink.in}
)yaml",
         .count = 1,
         .message = {"unknown stage 'scr' in 'scr.out'"},
         .line = 5,
         .column = 12,
         .stage = "scr"},
        {.name = "InputUsedAsFrom",
         .text = R"yaml(name: t
stages:
  src: {kind: CounterSource}
  p: {kind: Pass}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: p.in}
  - {from: p.in, to: sink.in}
)yaml",
         .count = 1,
         .message = {"'p.in' is not an output", "Pass outputs: out"},
         .line = 8,
         .column = 12,
         .stage = "p"},
        // Not checked: the count. The rejected connection p.out -> src.out still closes
        // a cycle src -> p -> src in the cycle check, a second (spurious) diagnostic.
        {.name = "OutputUsedAsTo",
         .text = R"yaml(name: t
stages:
  src: {kind: CounterSource}
  p: {kind: Pass}
connections:
  - {from: src.out, to: p.in}
  - {from: p.out, to: src.out}
)yaml",
         .count = 0,
         .message = {"'src.out' is not an input", "CounterSource inputs: none"},
         .line = 7,
         .column = 23,
         .stage = "src"},
        {.name = "PortTypeMismatch",
         .text = R"yaml(name: t
stages:
  src: {kind: CounterSource}
  other: {kind: OtherSink}
connections:
  - {from: src.out, to: other.in}
)yaml",
         .count = 1,
         .message = {"port types differ", "'src.out' emits Tick but 'other.in' takes Other"},
         .line = 6,
         .column = 5,
         .stage = "other"},
        {.name = "InputNotConnected",
         .text = R"yaml(name: t
stages:
  src: {kind: CounterSource}
  p: {kind: Pass}
  sink: {kind: CollectSink}
connections:
  - {from: src.out, to: sink.in}
)yaml",
         .message = {"input 'in' (Tick) is not connected, and it is not optional"},
         .line = 4,
         .column = 3,
         .stage = "p"},
        {.name = "InputConnectedTwice",
         .text = R"yaml(name: t
stages:
  a: {kind: CounterSource}
  b: {kind: CounterSource}
  sink: {kind: CollectSink}
connections:
  - {from: a.out, to: sink.in}
  - {from: b.out, to: sink.in}
)yaml",
         .message = {"input 'sink.in' is connected twice (first at line 7)"},
         .line = 8,
         .column = 5,
         .stage = "sink"},
        {.name = "CycleWithoutLatestInputIsRejected",
         .text = R"yaml(name: t
stages:
  a: {kind: Pass}
  b: {kind: Pass}
connections:
  - {from: a.out, to: b.in}
  - {from: b.out, to: a.in}
)yaml",
         .message = {"cycle without a latest input: a -> b -> a"},
         .line = 3,
         .column = 3,
         .stage = "a"},
        {.name = "SelfLoopIsRejected",
         .text = R"yaml(name: t
stages:
  a: {kind: Pass}
connections:
  - {from: a.out, to: a.in}
)yaml",
         .message = {"cycle without a latest input: a -> a"},
         .line = 3,
         .column = 3,
         .stage = "a"},
        {.name = "UnknownOverflowPolicy",
         .text = EdgeWith("overflow: drop_all"),
         .message = {"unknown overflow policy 'drop_all'",
                     "(allowed: block, drop_oldest, drop_newest)"},
         .line = 6,
         .column = 44,
         .stage = "",
         // The connection names a real output and input; only its overflow is wrong.
         // That is one problem, not two: the input is connected in the file.
         .absent = {"is not connected"}},
        {.name = "LatestInputWithBlockingOverflowIsRejected",
         .text = R"yaml(name: t
stages:
  fast: {kind: CounterSource}
  slow: {kind: CounterSource}
  hold: {kind: SampleAndHold}
connections:
  - {from: fast.out, to: hold.fast}
  - {from: slow.out, to: hold.slow, overflow: block}
)yaml",
         .message = {"'hold.slow' is a latest input",
                     "overflow must be drop_oldest or drop_newest"},
         .line = 8,
         .column = 5,
         .stage = "hold"},
        // ---- the file's structure ------------------------------------------------------
        {.name = "UnknownTopLevelKey",
         .text = "name: t\nthreads: 4\nstages:\n  src: {kind: CounterSource}\n",
         .message = {"unknown key 'threads' in the graph",
                     "allowed: name, clock, groups, stages, connections)"},
         .line = 2,
         .column = 1},
        {.name = "UnknownClock",
         .text = "name: t\nclock: wallclock\nstages:\n  src: {kind: CounterSource}\n",
         .message = {"unknown clock 'wallclock' (allowed: realtime, simulated"},
         .line = 2,
         .column = 8},
        {.name = "BadWaitStrategy",
         .text = R"yaml(name: t
groups:
  io: {cpu: 0, wait: sleep}
stages:
  src: {kind: CounterSource, group: io}
)yaml",
         .message = {"group 'io': unknown wait strategy 'sleep'",
                     "(allowed: spin, spin_then_park, park, poll)"},
         .line = 3,
         .column = 22},
        {.name = "PriorityZero",
         .text = R"yaml(name: t
groups:
  io: {priority: 0}
stages:
  src: {kind: CounterSource, group: io}
)yaml",
         .message = {"group 'io': priority must be a SCHED_FIFO priority 1..99"},
         .line = 3,
         .column = 18},
        {.name = "PriorityAbove99",
         .text = R"yaml(name: t
groups:
  io: {priority: 100}
stages:
  src: {kind: CounterSource, group: io}
)yaml",
         .message = {"group 'io': priority must be a SCHED_FIFO priority 1..99"},
         .line = 3,
         .column = 18},
        {.name = "PriorityNotANumber",
         .text = R"yaml(name: t
groups:
  io: {priority: x}
stages:
  src: {kind: CounterSource, group: io}
)yaml",
         .message = {"group 'io': priority must be a SCHED_FIFO priority 1..99"},
         .line = 3,
         .column = 18},
        {.name = "LockMemoryNotABool",
         .text = R"yaml(name: t
groups:
  io: {cpu: 0, lock_memory: maybe}
stages:
  src: {kind: CounterSource, group: io}
)yaml",
         .message = {"group 'io': lock_memory must be true or false"},
         .line = 3,
         .column = 29},
        {.name = "YamlSyntaxErrorReportsItsLine",
         .text = R"yaml(name: t
stages:
  src: {kind: CounterSource}
  sink: {kind: CollectSink]
connections:
  - {from: src.out, to: sink.in}
)yaml",
         .message = {"YAML syntax error: "},
         .line = 4,
         .column = 27,
         .message_starts = true},
        // ---- --set overrides: no place in the file, the override is the file -----------
        {.name = "SetOverrideOfAnUnknownClock",
         .text = kCounterGraph,
         .overrides = {"clock=sundial"},
         .message = {"unknown clock 'sundial'"},
         .file = "--set clock=sundial"},
        // The bad value came from the command line, not from line 1 of the file.
        {.name = "SetOverrideValueIsValidated",
         .text = kCounterGraph,
         .overrides = {"src.rate_hz=-1"},
         .message = {"rate_hz = -1: must be finite and >= 0 Hz"},
         .file = "--set src.rate_hz=-1",
         .stage = "src"},
        {.name = "SetOverrideOfAnUnknownParameterNamesTheOverride",
         .text = kCounterGraph,
         .overrides = {"src.rate=5"},
         .message = {"unknown parameter 'rate'"},
         .file = "--set src.rate=5",
         .stage = "src"},
        {.name = "SetOverrideOfAnUnknownStage",
         .text = kCounterGraph,
         .overrides = {"scr.rate_hz=5"},
         .message = {"unknown stage 'scr'"},
         .file = "--set scr.rate_hz=5"},
        // `--set src.rate_hz=` says nothing about the value; silently keeping the file's
        // value would hide a typo on the command line.
        {.name = "SetOverrideWithoutAValueIsRejected",
         .text = kCounterGraph,
         .overrides = {"src.rate_hz="},
         .message = {"missing value: expected --set stage.param=value"},
         .file = "--set src.rate_hz="},
        {.name = "SetOverrideValueThatIsNotYaml",
         .text = kCounterGraph,
         .overrides = {"src.rate_hz=[1"},
         .message = {"value is not YAML"},
         .file = "--set src.rate_hz=[1"},
    };
    // Capacities that are not a power of two from 2 to 2^24, or not an integer; each is
    // one problem, not also "input not connected".
    const std::vector<std::pair<std::string, std::string>> capacities = {
        {"3", "3"}, {"0", "0"}, {"100", "100"}, {"1", "1"}};
    for (const auto& [capacity, id] : capacities) {
      c.push_back({.name = "CapacityNotAPowerOfTwo_" + id,
                   .text = EdgeWith("capacity: " + capacity),
                   .message = {"capacity must be a power of two from 2 to 16777216",
                               "got '" + capacity + "'"},
                   .line = 6,
                   .column = 44,
                   .stage = "",
                   .absent = {"is not connected"}});
    }
    const std::vector<std::pair<std::string, std::string>> not_integers = {
        {"6.4", "fraction"}, {"lots", "text"}, {"[64]", "list"}};
    for (const auto& [capacity, id] : not_integers) {
      c.push_back({.name = "CapacityNotAnInteger_" + id,
                   .text = EdgeWith("capacity: " + capacity),
                   .message = {"capacity must be a power of two"},
                   .line = 6,
                   .column = 44,
                   .stage = "",
                   .absent = {"is not connected"}});
    }
    const std::vector<std::pair<std::string, std::string>> malformed = {
        {"src.rate_hz", "NoEquals"},
        {"rate_hz=5", "NoStage"},
        {".rate_hz=5", "EmptyStage"},
        {"src.=5", "EmptyParam"},
        {"src=a.b", "DotInTheValue"}};
    for (const auto& [o, id] : malformed) {
      c.push_back({.name = "MalformedSetOverride_" + id,
                   .text = kCounterGraph,
                   .overrides = {o},
                   .message = {"expected --set stage.param=value"},
                   .file = "--set " + o});
    }
    return c;
  }();
  return cases;
}

class LoaderError : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(LoaderError, NamesThePlaceTheStageAndTheRule) {
  const ErrorCase& c = GetParam();
  SCOPED_TRACE(c.text);
  const std::vector<Diagnostic> diagnostics = Problems(c.text, c.catalog(), c.overrides);
  if (c.count > 0) {
    EXPECT_EQ(diagnostics.size(), c.count) << Dump(diagnostics);
  }
  ASSERT_FALSE(c.message.empty());
  EXPECT_EQ(Count(diagnostics, c.message.front()), 1) << Dump(diagnostics);
  const Diagnostic* d = Find(diagnostics, c.message.front());
  ASSERT_NE(d, nullptr) << "no '" << c.message.front() << "' in\n" << Dump(diagnostics);
  for (const std::string& part : c.message) EXPECT_THAT(d->message, HasSubstr(part));
  if (c.message_starts) {
    EXPECT_THAT(d->message, StartsWith(c.message.front()));
  }
  EXPECT_EQ(d->file, c.file) << d->ToString();
  EXPECT_EQ(d->line, c.line) << d->ToString();
  EXPECT_EQ(d->column, c.column) << d->ToString();
  EXPECT_EQ(d->stage, c.stage) << d->ToString();
  for (const std::string& part : c.absent)
    EXPECT_EQ(Count(diagnostics, part), 0) << Dump(diagnostics);
  // A problem in an override has no place in the file, and says it came from --set.
  if (!c.overrides.empty() && c.line == 0) {
    EXPECT_THAT(d->ToString(), HasSubstr("--set"));
  }
}

INSTANTIATE_TEST_SUITE_P(GraphLoader, LoaderError, ::testing::ValuesIn(ErrorCases()),
                         [](const ::testing::TestParamInfo<ErrorCase>& info) {
                           return info.param.name;
                         });

// ---------------------------------------------------------------------------------------
// Graphs the rules accept.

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
// --set overrides that apply.

TEST(GraphLoaderTest, SetOverrideChangesAParameter) {
  const auto plain = Loads(kCounterGraph);
  ASSERT_NE(plain, nullptr);
  EXPECT_EQ(plain->FindStage("src")->period_ns(), 1'000'000);

  const auto overridden = Loads(kCounterGraph, TestCatalog(), {"src.rate_hz=100"});
  ASSERT_NE(overridden, nullptr);
  EXPECT_EQ(overridden->FindStage("src")->period_ns(), 10'000'000);
}

// --set clock=... runs a graph under another clock (e.g. a simulated experiment live);
// an unknown clock is a row of kErrorCases.
TEST(GraphLoaderTest, SetOverrideChangesTheClock) {
  const auto live = Loads(kCounterGraph, TestCatalog(), {"clock=simulated"});
  ASSERT_NE(live, nullptr);
  EXPECT_EQ(live->clock_mode(), ClockMode::kSimulated);
  const auto back = Loads(kCounterGraph, TestCatalog(), {"clock=simulated", "clock=realtime"});
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(back->clock_mode(), ClockMode::kRealtime);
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

// Diagnostics come out in file order (line, then column), --set problems last, whatever
// order the loader finds them in: here the clock (parsed first) is at the end of the
// file, the connections (parsed after the stages) come first, the unknown group (checked
// after every stage is parsed) and the parameter rule (checked when the stage is built)
// share a line, and the --set problem is found before any stage is built.
TEST(GraphLoaderTest, DiagnosticsAreSortedByPositionSetProblemsLast) {
  const auto diagnostics = Problems(R"yaml(name: order
connections:
  - {from: src.out, to: sink.in, capacity: 3}
stages:
  src: {kind: CounterSource, params: {rate_hz: -1}, group: gpu}
  sink: {kind: CollectSink}
  p: {kind: Pas}
clock: wallclock
)yaml",
                                    TestCatalog(), {"scr.rate_hz=5"});
  struct Expected {
    int line;
    int column;
    std::string text;
  };
  const std::vector<Expected> expected = {
      {3, 44, "capacity must be a power of two"},
      {5, 48, "rate_hz = -1: must be finite and >= 0 Hz"},
      {5, 60, "unknown group 'gpu'"},
      {7, 13, "unknown stage kind 'Pas'"},
      {8, 8, "unknown clock 'wallclock'"},
      {0, 0, "unknown stage 'scr'"},
  };
  ASSERT_EQ(diagnostics.size(), expected.size()) << Dump(diagnostics);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(diagnostics[i].ToString());
    EXPECT_THAT(diagnostics[i].message, HasSubstr(expected[i].text));
    EXPECT_EQ(diagnostics[i].line, expected[i].line);
    EXPECT_EQ(diagnostics[i].column, expected[i].column);
  }
  EXPECT_EQ(diagnostics.back().file, "--set scr.rate_hz=5");
}

// One stage with several broken parameter rules reports every one in one load, each at
// its own value and naming its field and rule (ShearSlip's params state their rules in
// Visit, pipeline/params.h).
TEST(GraphLoaderTest, EveryBrokenRuleOfAStageIsReportedAtOnce) {
  const auto diagnostics = Problems(R"yaml(name: rules
stages:
  slip:
    kind: ShearSlip
    params:
      gate_m: -1
      velocity_frames: 1
      slip_dr_m: 0
)yaml",
                                    BuiltinCatalog());
  struct Expected {
    int line;
    int column;
    std::string text;
  };
  const std::vector<Expected> expected = {
      {6, 15, "gate_m = -1: must be finite and > 0 m"},
      {7, 24, "velocity_frames = 1: must be in [2, 64]"},
      {8, 18, "slip_dr_m = 0: must be finite and > 0 m"},
  };
  std::vector<Diagnostic> rules;
  for (const Diagnostic& d : diagnostics) {
    if (d.message.find("not connected") == std::string::npos) rules.push_back(d);
  }
  ASSERT_EQ(rules.size(), expected.size()) << Dump(diagnostics);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(rules[i].ToString());
    EXPECT_THAT(rules[i].message, HasSubstr(expected[i].text));
    EXPECT_EQ(rules[i].line, expected[i].line);
    EXPECT_EQ(rules[i].column, expected[i].column);
    EXPECT_EQ(rules[i].stage, "slip");
  }
}

// ---------------------------------------------------------------------------------------
// Sections: top-level keys that stage libraries register (pipeline/graph_section.h).

/// TestCatalog's kinds and a section `taps: [stage.port, ...]` that hangs a CollectSink
/// "tap:<stage.port>" on each listed port.
const Catalog& TapCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<testing::CounterSource>();
    c.Add<testing::CollectSink>();
    c.AddSection({"taps", "[stage.port, ...] collects each port",
                  [](const YAML::Node& node, SectionContext& context) {
                    if (!node.IsSequence()) {
                      context.Problem(node, "'taps' must be a list of stage.port");
                      return;
                    }
                    for (const YAML::Node& entry : node) {
                      ConnectionConfig edge;
                      edge.position = PositionOf(entry);
                      if (!context.PortRef(entry, edge.from, "tap")) continue;
                      StageConfig s;
                      s.name = "tap:" + edge.from.ToString();
                      s.kind = "CollectSink";
                      s.group = std::string(kDefaultGroup);
                      s.position = s.kind_position = s.group_position = PositionOf(entry);
                      edge.to = {s.name, "in", edge.position};
                      context.config().stages.push_back(std::move(s));
                      context.config().connections.push_back(std::move(edge));
                    }
                  }});
    return c;
  }();
  return catalog;
}

TEST(GraphLoaderTest, ASectionTheCatalogRegistersExpandsIntoStages) {
  const auto graph = Loads(R"yaml(name: t
stages:
  src: {kind: CounterSource}
taps: [src.out]
)yaml",
                           TapCatalog());
  ASSERT_NE(graph, nullptr);
  const Stage* tap = graph->FindStage("tap:src.out");
  ASSERT_NE(tap, nullptr);
  EXPECT_EQ(tap->kind(), "CollectSink");
  ASSERT_EQ(graph->edges().size(), 1u);
  EXPECT_EQ(graph->edges()[0]->name(), "src.out->tap:src.out.in");

  // The section's problems are diagnostics like any other, where they are written.
  const auto diagnostics =
      Problems("name: t\nstages:\n  src: {kind: CounterSource}\ntaps: 3\n", TapCatalog());
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_THAT(diagnostics[0].message, HasSubstr("'taps' must be a list of stage.port"));
  EXPECT_EQ(diagnostics[0].line, 4);
  EXPECT_EQ(diagnostics[0].column, 7);
}

TEST(GraphLoaderTest, UnknownTopLevelKeyListsTheCatalogsSections) {
  const std::string text = "name: t\nthreads: 4\nstages:\n  src: {kind: CounterSource}\n";
  const auto with_taps = Problems(text, TapCatalog());
  ASSERT_EQ(with_taps.size(), 1u) << Dump(with_taps);
  EXPECT_THAT(with_taps[0].message,
              HasSubstr("(allowed: name, clock, groups, stages, connections, taps)"));
  EXPECT_EQ(with_taps[0].line, 2);
  EXPECT_EQ(with_taps[0].column, 1);
  // The shipped catalog: the stage libraries' publish and record sections.
  const auto shipped = Problems(text, BuiltinCatalog());
  const Diagnostic* d = Find(shipped, "unknown key 'threads' in the graph");
  ASSERT_NE(d, nullptr) << Dump(shipped);
  EXPECT_THAT(d->message, HasSubstr("publish"));
  EXPECT_THAT(d->message, HasSubstr("record"));
}

TEST(GraphLoaderTest, ACatalogWithoutSectionsRejectsPublish) {
  ASSERT_TRUE(TestCatalog().sections().empty());
  const auto diagnostics = Problems(R"yaml(name: t
stages:
  src: {kind: CounterSource}
publish:
  - {from: src.out, topic: vtp/ticks}
)yaml");
  ASSERT_EQ(diagnostics.size(), 1u) << Dump(diagnostics);
  EXPECT_THAT(diagnostics[0].message, HasSubstr("unknown key 'publish' in the graph"));
  EXPECT_THAT(diagnostics[0].message,
              HasSubstr("(allowed: name, clock, groups, stages, connections)"));
  EXPECT_EQ(diagnostics[0].line, 4);
  EXPECT_EQ(diagnostics[0].column, 1);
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
