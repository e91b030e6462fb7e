/// @file
/// The graph file's `view:` section (stages/view/view_section.h): one View stage "view"
/// in its own group, over edges that drop the oldest message, reading the listed
/// streams, or, with no list, every output of the graph of a type View shows.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/view/view.h"
#include "stages/view/view_streams.h"

namespace vtp {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr const char* kTactileGraph = R"yaml(name: t
clock: simulated
stages:
  left_array:
    kind: TactileSim
    params: {rows: 8, cols: 8, pitch_m: 0.005, rate_hz: 100, seed: 1}
  left_calib: {kind: TaxelCalibration, params: {gain_pa_per_count: 10, tare_frames: 2}}
  left_contacts: {kind: ContactFeatures, params: {threshold_pa: 150}}
  left_slip: {kind: ShearSlip}
  left_sink: {kind: ContactSink}
connections:
  - {from: left_array.frames, to: left_calib.raw}
  - {from: left_calib.frames, to: left_contacts.frames}
  - {from: left_contacts.contacts, to: left_slip.features}
  - {from: left_slip.contacts, to: left_sink.contacts}
  - {from: left_slip.events, to: left_sink.events}
)yaml";

std::string Problems(const std::string& text) {
  try {
    Graph::FromText(text, "g.yaml", BuiltinCatalog());
  } catch (const GraphError& e) {
    std::string out;
    for (const Diagnostic& d : e.diagnostics()) out += d.ToString() + "\n";
    return out;
  }
  return "";
}

std::vector<const EdgeBase*> EdgesInto(const Graph& graph, const Stage* stage) {
  std::vector<const EdgeBase*> edges;
  for (const auto& e : graph.edges()) {
    if (e->consumer == stage) edges.push_back(e.get());
  }
  return edges;
}

TEST(ViewSection, WithoutStreamsOffersEveryOutputOfAShowableType) {
  const auto graph = Graph::FromText(std::string(kTactileGraph) + "view: {listen: \"0\"}\n",
                                     "g.yaml", BuiltinCatalog());
  Stage* view = graph->FindStage("view");
  ASSERT_NE(dynamic_cast<View*>(view), nullptr);
  std::set<std::string> expected;
  for (const Stage* s : graph->stages()) {
    if (s == view) continue;
    for (const OutputPortBase* o : s->outputs()) {
      if (view_internal::IsViewableType(o->type_name())) {
        expected.insert(s->name() + "." + o->name());
      }
    }
  }
  std::set<std::string> inputs;
  for (const InputPortBase* in : view->inputs()) inputs.insert(in->name());
  EXPECT_EQ(inputs, expected);
  // Every output of this graph is one View shows: the sensor's raw and calibrated
  // frames, both contact sets and the events.
  EXPECT_TRUE(expected.count("left_array.frames"));
  EXPECT_TRUE(expected.count("left_calib.frames"));
  EXPECT_TRUE(expected.count("left_slip.contacts"));
  EXPECT_TRUE(expected.count("left_slip.events"));
  const auto edges = EdgesInto(*graph, view);
  ASSERT_EQ(edges.size(), expected.size());
  for (const EdgeBase* e : edges) {
    EXPECT_EQ(e->overflow(), Overflow::kDropOldest) << e->name();
    EXPECT_EQ(e->capacity(), 16u) << e->name();
  }
  // Its own group, so that the graph's threads never run it, which polls, so that no
  // producer pays a wake-up for it.
  EXPECT_NE(graph->GroupOf(view), graph->GroupOf(graph->FindStage("left_slip")));
  EXPECT_EQ(graph->config().FindGroup("view")->wait, WaitStrategy::kPoll);
}

TEST(ViewSection, ListedStreamsWithTheirEdgeOptions) {
  const auto graph =
      Graph::FromText(std::string(kTactileGraph) +
                          "view: {listen: \"127.0.0.1:0\", streams: [left_slip.contacts, "
                          "left_calib.frames], capacity: 4, max_rate_hz: 10}\n",
                      "g.yaml", BuiltinCatalog());
  Stage* view = graph->FindStage("view");
  ASSERT_NE(view, nullptr);
  std::vector<std::string> inputs;
  for (const InputPortBase* in : view->inputs()) inputs.push_back(in->name());
  EXPECT_THAT(inputs, ElementsAre("left_slip.contacts", "left_calib.frames"));
  for (const EdgeBase* e : EdgesInto(*graph, view)) {
    EXPECT_EQ(e->capacity(), 4u);
    EXPECT_EQ(e->overflow(), Overflow::kDropOldest);
  }
}

TEST(ViewSection, BadSectionsAreReportedWhereWritten) {
  const std::string base = kTactileGraph;
  EXPECT_THAT(Problems(base + "view: 8765\n"), HasSubstr("'view' must be a map"));
  EXPECT_THAT(Problems(base + "view: {streams: left_slip.contacts}\n"),
              HasSubstr("must be a list of stage.port"));
  EXPECT_THAT(Problems(base + "view: {streams: [gone.out]}\n"), HasSubstr("unknown stage 'gone'"));
  EXPECT_THAT(Problems(base + "view: {listen: \"here:there\"}\n"), HasSubstr("listen"));
  EXPECT_THAT(Problems(base + "view: {listen: \"0\", max_rate_hz: -1}\n"),
              HasSubstr("max_rate_hz"));
  EXPECT_THAT(Problems(base + "view: {listen: \"0\", jpeg_quality: 0}\n"),
              HasSubstr("jpeg_quality"));
  // The problem is reported where the value is written (line 17, column 34).
  EXPECT_THAT(Problems(base + "view: {listen: \"0\", max_rate_hz: -1}\n"),
              HasSubstr("g.yaml:17:34"));
}

TEST(ViewSection, AStageNamedViewInTheFileIsAConflict) {
  const std::string text = std::string(kTactileGraph) +
                           "  - {from: left_slip.contacts, to: view.in}\nview: {listen: \"0\"}\n";
  std::string with_stage = text;
  with_stage.replace(with_stage.find("  left_sink:"), 0, "  view: {kind: ContactSink}\n");
  EXPECT_THAT(Problems(with_stage), HasSubstr("makes a stage 'view', which the file also defines"));
}

}  // namespace
}  // namespace vtp
