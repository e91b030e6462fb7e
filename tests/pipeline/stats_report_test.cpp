// StatsReporter::Json, the `--stats-json` document: it parses, has the documented schema
// (keys, order, types), and names that need escaping come back as they went in.
#include "pipeline/stats_report.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pipeline/executor.h"
#include "tests/testing/test_stages.h"

namespace vtp {
namespace {

using nlohmann::ordered_json;

// A quote, a backslash, a tab, a control character and non-ASCII (UTF-8) in each name.
const std::string kGraphName = "we\"ird \\ g\xc3\xbcrtel\t\x01 \xe2\x86\x92";
const std::string kSource = "s\"rc\\\xc3\xa9";
const std::string kSink = "si\tnk";

std::unique_ptr<Graph> OddlyNamedGraph() {
  return Graph::FromText(
      "name: \"we\\\"ird \\\\ g\\u00fcrtel\\t\\x01 \\u2192\"\n"
      "clock: simulated\n"
      "stages:\n"
      "  \"s\\\"rc\\\\\\u00e9\": {kind: CounterSource, params: {rate_hz: 1000, count: 20}}\n"
      "  \"si\\tnk\": {kind: CollectSink}\n"
      "connections:\n"
      "  - {from: \"s\\\"rc\\\\\\u00e9.out\", to: \"si\\tnk.in\", capacity: 8, overflow: "
      "block}\n",
      "odd.yaml", testing::TestCatalog());
}

std::vector<std::string> Keys(const ordered_json& object) {
  std::vector<std::string> keys;
  for (const auto& item : object.items()) keys.push_back(item.key());
  return keys;
}

void ExpectSummary(const ordered_json& s) {
  EXPECT_EQ(Keys(s), (std::vector<std::string>{"count", "mean_ns", "p50_ns", "p99_ns", "p999_ns",
                                               "max_ns"}));
  for (const char* key : {"count", "p50_ns", "p99_ns", "p999_ns", "max_ns"}) {
    EXPECT_TRUE(s[key].is_number_unsigned()) << key << ": " << s;
  }
  EXPECT_TRUE(s["mean_ns"].is_number()) << s;
}

TEST(StatsReportJson, ParsesWithTheSchemaAndNamesRoundTrip) {
  std::unique_ptr<Graph> graph = OddlyNamedGraph();
  ASSERT_NE(graph, nullptr);
  ASSERT_EQ(graph->name(), kGraphName);  // YAML gave the bytes meant
  Executor executor(*graph, RunOptions{});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(20'000'000'000));
  executor.Join();

  const std::string text = StatsReporter(*graph).Json(executor.ElapsedNs());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.find('\n'), text.size() - 1) << "one line: " << text;
  const ordered_json j = ordered_json::parse(text);

  EXPECT_EQ(Keys(j), (std::vector<std::string>{"graph", "clock", "elapsed_s", "failure", "stages",
                                               "edges"}));
  EXPECT_EQ(j["graph"], kGraphName);
  EXPECT_EQ(j["clock"], "simulated");
  EXPECT_TRUE(j["elapsed_s"].is_number_float());
  EXPECT_TRUE(j["failure"].is_null());

  ASSERT_EQ(j["stages"].size(), 2u);
  EXPECT_EQ(j["stages"][0]["name"], kSource);
  EXPECT_EQ(j["stages"][0]["kind"], "CounterSource");
  EXPECT_EQ(j["stages"][1]["name"], kSink);
  for (const ordered_json& s : j["stages"]) {
    EXPECT_EQ(Keys(s),
              (std::vector<std::string>{"name", "kind", "processed", "messages", "rate_hz",
                                        "bad_inputs", "late_frames", "process_ns", "latency_ns"}));
    EXPECT_TRUE(s["processed"].is_number_unsigned()) << s;
    EXPECT_TRUE(s["messages"].is_number_unsigned()) << s;
    EXPECT_GE(s["processed"].get<std::uint64_t>(), 20u) << s;
    EXPECT_TRUE(s["rate_hz"].is_number_float()) << s;
    EXPECT_TRUE(s["bad_inputs"].is_number_unsigned()) << s;
    EXPECT_TRUE(s["late_frames"].is_number_unsigned()) << s;
    ExpectSummary(s["process_ns"]);
    ExpectSummary(s["latency_ns"]);
  }

  ASSERT_EQ(j["edges"].size(), 1u);
  const ordered_json& e = j["edges"][0];
  EXPECT_EQ(Keys(e), (std::vector<std::string>{"name", "overflow", "capacity", "pushed", "popped",
                                               "rate_hz", "depth_high_water", "dropped_oldest",
                                               "dropped_newest", "latency_ns"}));
  EXPECT_EQ(e["name"], graph->edges()[0]->name());
  EXPECT_NE(e["name"].get<std::string>().find(kSource), std::string::npos) << e;
  EXPECT_EQ(e["overflow"], "block");
  EXPECT_EQ(e["capacity"], 8);
  EXPECT_EQ(e["pushed"], 20);
  EXPECT_TRUE(e["rate_hz"].is_number_float());
  ExpectSummary(e["latency_ns"]);
}

TEST(StatsReportJson, FailureStageAndMessageRoundTrip) {
  std::unique_ptr<Graph> graph = OddlyNamedGraph();
  ASSERT_NE(graph, nullptr);
  const std::string message = "bad \"value\"\n\tat C:\\path \x7f\x1f \xce\xbb";
  const ordered_json j = ordered_json::parse(StatsReporter(*graph).Json(0, kSource, message));
  EXPECT_EQ(j["failure"], (ordered_json{{"stage", kSource}, {"message", message}}));
  EXPECT_EQ(j["elapsed_s"], 0.0);
  EXPECT_EQ(j["stages"][0]["rate_hz"], 0.0);  // no time elapsed: 0, not a division by 0
}

TEST(StatsReportJson, InvalidUtf8IsReplacedNotThrown) {
  // A failure message carries whatever bytes the stage put in its exception.
  std::unique_ptr<Graph> graph = OddlyNamedGraph();
  ASSERT_NE(graph, nullptr);
  std::string text;
  ASSERT_NO_THROW(text = StatsReporter(*graph).Json(0, kSink, "bad \xff byte"));
  const ordered_json j = ordered_json::parse(text);
  EXPECT_EQ(j["failure"]["message"], "bad \xef\xbf\xbd byte");  // U+FFFD
}

}  // namespace
}  // namespace vtp
