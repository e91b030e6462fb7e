// The `vtpipe` command as a user runs it: a child process, its exit status, stdout and
// stderr (README, docs/runtime.md). Exit codes: 0 ok (also after SIGINT/SIGTERM), 1 a stage failed,
// 2 a bad graph, parameter or command line.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "stages/builtin_catalog.h"

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  ASSERT_TRUE(out.good()) << "cannot write " << path;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// graphs/demo.yaml: relative to the working directory (ctest runs in the source tree), or
/// found from this file's path.
std::string DemoGraph() {
  if (fs::exists("graphs/demo.yaml")) return "graphs/demo.yaml";
  const fs::path from_source = fs::path(__FILE__).parent_path() / "../../graphs/demo.yaml";
  return fs::weakly_canonical(from_source).string();
}

/// A running `vtpipe`, its stdout and stderr going to files.
class Child {
 public:
  /// `launcher`, if given, is a command that runs vtpipe: it gets the vtpipe path and
  /// `args` as its last arguments (e.g. a shell that sets a limit and execs "$0" "$@").
  Child(const std::vector<std::string>& args, const fs::path& out, const fs::path& err,
        const std::vector<std::string>& launcher = {})
      : out_(out), err_(err) {
    std::vector<std::string> argv_strings = launcher;
    argv_strings.push_back(VTPIPE_BINARY);
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_strings) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const char* program = launcher.empty() ? VTPIPE_BINARY : launcher.front().c_str();
    const int rc = posix_spawn(&pid_, program, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      ADD_FAILURE() << "cannot start " << program << ": " << std::strerror(rc);
      pid_ = -1;
    }
  }
  ~Child() {
    if (pid_ > 0 && !status_) {
      kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }

  /// Waits up to `timeout` for the child to end; its wait status, or nullopt (the child is
  /// then killed with SIGKILL).
  std::optional<int> Wait(std::chrono::duration<double> timeout) {
    if (pid_ <= 0) return std::nullopt;
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    for (;;) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        status_ = status;
        return status_;
      }
      if (Clock::now() >= until) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        status_ = status;
        return std::nullopt;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  std::string out() const { return ReadFile(out_); }
  std::string err() const { return ReadFile(err_); }

 private:
  fs::path out_;
  fs::path err_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

struct Outcome {
  bool ended = false;  // false: killed after the timeout
  int exit_code = -1;  // -1 unless it exited normally
  int signal = 0;      // the signal that ended it, if one did
  std::string out;
  std::string err;
};

std::ostream& operator<<(std::ostream& os, const Outcome& o) {
  return os << "ended " << o.ended << ", exit " << o.exit_code << ", signal " << o.signal
            << "\n--- stdout:\n"
            << o.out << "\n--- stderr:\n"
            << o.err;
}

class VtpipeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "vtpipe_cli_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr) << "mkdtemp " << pattern;
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  fs::path Path(const std::string& name) const { return dir_ / name; }

  std::string Graph(const std::string& name, const std::string& text) {
    const fs::path path = Path(name);
    WriteFile(path, text);
    return path.string();
  }

  /// Runs `vtpipe args...` to the end (or kills it after `timeout`).
  Outcome Run(const std::vector<std::string>& args,
              std::chrono::duration<double> timeout = std::chrono::seconds(30),
              const std::vector<std::string>& launcher = {}) {
    const std::string id = std::to_string(runs_++);
    Child child(args, Path("out" + id), Path("err" + id), launcher);
    Outcome o;
    const std::optional<int> status = child.Wait(timeout);
    o.ended = status.has_value();
    if (status && WIFEXITED(*status)) o.exit_code = WEXITSTATUS(*status);
    if (status && WIFSIGNALED(*status)) o.signal = WTERMSIG(*status);
    o.out = child.out();
    o.err = child.err();
    return o;
  }

  fs::path dir_;
  int runs_ = 0;
};

// A graph with three problems, at known places.
constexpr const char* kBadGraph =
    "name: bad\n"                                              // 1
    "clock: realtime\n"                                        // 2
    "stages:\n"                                                // 3
    "  src:\n"                                                 // 4
    "    kind: TactileSimm\n"                                  // 5: unknown kind, col 11
    "  sink:\n"                                                // 6
    "    kind: FrameSink\n"                                    // 7
    "    params: {print_every: -1}\n"                          // 8: out of range, col 27
    "connections:\n"                                           // 9
    "  - {from: src.frames, to: sink.frames, capacity: 3}\n";  // 10: capacity, col 51

// Runs until stopped: two threads, a lossless edge.
constexpr const char* kEndlessGraph =
    "name: endless\n"
    "clock: realtime\n"
    "groups: {sensors: {wait: spin_then_park}, sinks: {wait: park}}\n"
    "stages:\n"
    "  array:\n"
    "    kind: TactileSim\n"
    "    group: sensors\n"
    "    params: {rows: 8, cols: 8, rate_hz: 500}\n"
    "  sink:\n"
    "    kind: FrameSink\n"
    "    group: sinks\n"
    "connections:\n"
    "  - {from: array.frames, to: sink.frames, capacity: 16, overflow: block}\n";

/// Every line of `err` but the summary has the form "file:line:col: ..."; returns how many.
int ExpectPositionedLines(const std::string& err, const std::string& file) {
  std::istringstream lines(err);
  std::string line;
  int positioned = 0;
  const std::regex located(
      "^" + std::regex_replace(file, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
      R"(:[0-9]+:[0-9]+: .+)");
  while (std::getline(lines, line)) {
    if (line.empty() || Contains(line, "problem")) continue;
    EXPECT_TRUE(std::regex_match(line, located)) << "not file:line:col: " << line;
    ++positioned;
  }
  EXPECT_GT(positioned, 0) << err;
  return positioned;
}

// ---- validate --------------------------------------------------------------------------

TEST_F(VtpipeTest, ValidateBadGraphExits2WithEveryProblemAndItsPosition) {
  const std::string g = Graph("bad.yaml", kBadGraph);
  const Outcome o = Run({"validate", g});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 2) << o;
  EXPECT_TRUE(Contains(o.err, g + ":5:11: stage 'src': unknown stage kind 'TactileSimm'")) << o;
  EXPECT_TRUE(Contains(o.err, "did you mean 'TactileSim'")) << o;
  EXPECT_TRUE(Contains(o.err, g + ":8:27: stage 'sink': print_every = -1")) << o;
  EXPECT_TRUE(Contains(o.err, g + ":10:51: capacity must be a power of two")) << o;
  // sink.frames has a (wrong) connection: it is not reported a second time as unconnected.
  EXPECT_FALSE(Contains(o.err, "is not connected")) << o;
  EXPECT_EQ(ExpectPositionedLines(o.err, g), 3) << o;
  EXPECT_TRUE(Contains(o.err, "3 problems in " + g)) << o;
}

TEST_F(VtpipeTest, ValidateDemoGraphExits0) {
  const Outcome o = Run({"validate", DemoGraph()});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 0) << o;
  EXPECT_TRUE(Contains(o.out, "ok")) << o;
  EXPECT_TRUE(o.err.empty()) << o;
}

TEST_F(VtpipeTest, ValidateMissingFileExits2) {
  const Outcome o = Run({"validate", Path("nope.yaml").string()});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 2) << o;
  EXPECT_TRUE(Contains(o.err, "nope.yaml")) << o;
}

TEST_F(VtpipeTest, ValidateSetOutOfRangeExits2NamingTheField) {
  const Outcome o = Run({"validate", DemoGraph(), "--set", "left_array.rate_hz=-5"});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 2) << o;
  EXPECT_TRUE(Contains(o.err, "left_array")) << o;
  EXPECT_TRUE(Contains(o.err, "rate_hz = -5")) << o;
}

TEST_F(VtpipeTest, ValidateSetUnknownStageExits2) {
  const Outcome o = Run({"validate", DemoGraph(), "--set", "no_such_stage.rate_hz=5"});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 2) << o;
  EXPECT_TRUE(Contains(o.err, "no_such_stage")) << o;
}

// ---- stages ----------------------------------------------------------------------------

TEST_F(VtpipeTest, StagesListsEveryKindWithParams) {
  const Outcome o = Run({"stages"});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 0) << o;
  EXPECT_TRUE(Contains(o.out, "TactileSim (source)")) << o;
  EXPECT_TRUE(Contains(o.out, "rate_hz: double = 1000 [Hz]")) << o;
  EXPECT_TRUE(Contains(o.out, "pitch_m: double = 0.005 [m]")) << o;
  EXPECT_TRUE(Contains(o.out, "frames: TactileFrame (out)")) << o;
  EXPECT_TRUE(Contains(o.out, "FrameSink")) << o;
  EXPECT_TRUE(Contains(o.out, "frames: TactileFrame (in, queue)")) << o;
}

TEST_F(VtpipeTest, StagesJsonListsEveryKindWithParams) {
  const Outcome o = Run({"stages", "--json"});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 0) << o;
  EXPECT_TRUE(Contains(o.out, "\"kind\":\"TactileSim\"")) << o;
  EXPECT_TRUE(Contains(o.out, "\"kind\":\"FrameSink\"")) << o;
  EXPECT_TRUE(Contains(o.out,
                       "{\"name\":\"rate_hz\",\"type\":\"double\",\"default\":\"1000\","
                       "\"unit\":\"Hz\""))
      << o;
  EXPECT_TRUE(Contains(o.out,
                       "{\"name\":\"pitch_m\",\"type\":\"double\",\"default\":\"0.005\","
                       "\"unit\":\"m\""))
      << o;
  // Well-formed enough: one array, balanced brackets and braces outside strings.
  int square = 0, curly = 0;
  bool in_string = false, escaped = false;
  for (const char c : o.out) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') in_string = true;
    square += (c == '[') - (c == ']');
    curly += (c == '{') - (c == '}');
    ASSERT_GE(square, 0);
    ASSERT_GE(curly, 0);
  }
  EXPECT_EQ(square, 0);
  EXPECT_EQ(curly, 0);
  EXPECT_FALSE(in_string);
  EXPECT_EQ(o.out.find_first_not_of(" \n"), o.out.find('['));
}

TEST_F(VtpipeTest, StagesJsonParsesAndEveryStringRoundTrips) {
  const Outcome o = Run({"stages", "--json"});
  ASSERT_EQ(o.exit_code, 0) << o;
  const nlohmann::json kinds = nlohmann::json::parse(o.out);
  const vtp::Catalog& catalog = vtp::BuiltinCatalog();
  ASSERT_TRUE(kinds.is_array());
  ASSERT_EQ(kinds.size(), catalog.kinds().size());
  std::size_t i = 0;
  for (const vtp::KindInfo& k : catalog.kinds()) {
    const nlohmann::json& j = kinds[i++];
    EXPECT_EQ(j["kind"], k.kind);
    EXPECT_EQ(j["doc"], k.doc) << k.kind;
    EXPECT_EQ(j["source"], k.is_source) << k.kind;
    ASSERT_EQ(j["ports"].size(), k.ports.size()) << k.kind;
    for (std::size_t p = 0; p < k.ports.size(); ++p) {
      const nlohmann::json& port = j["ports"][p];
      EXPECT_EQ(port["name"], k.ports[p].name);
      EXPECT_EQ(port["type"], k.ports[p].type);
      EXPECT_EQ(port["direction"], k.ports[p].is_input ? "in" : "out");
      EXPECT_EQ(port.contains("mode"), k.ports[p].is_input);
      if (k.ports[p].is_input) {
        EXPECT_EQ(port["optional"], k.ports[p].optional);
      }
    }
    ASSERT_EQ(j["params"].size(), k.params.size()) << k.kind;
    for (std::size_t p = 0; p < k.params.size(); ++p) {
      const nlohmann::json& param = j["params"][p];
      const vtp::ParamInfo& info = k.params[p];
      EXPECT_EQ(param, (nlohmann::json{{"name", info.name},
                                       {"type", info.type},
                                       {"default", info.default_value},
                                       {"unit", info.unit},
                                       {"doc", info.doc},
                                       {"required", info.required},
                                       {"rules", info.rules}}))
          << k.kind;
    }
  }
}

TEST_F(VtpipeTest, StagesShowEachParametersRulesAndTheSections) {
  const Outcome json = Run({"stages", "--json"});
  ASSERT_EQ(json.exit_code, 0) << json;
  bool found = false;
  for (const nlohmann::json& k : nlohmann::json::parse(json.out)) {
    if (k["kind"] != "ShearSlip") continue;
    for (const nlohmann::json& p : k["params"]) {
      if (p["name"] == "velocity_frames") {
        EXPECT_EQ(p["rules"], nlohmann::json::array({"in [2, 64]"}));
        found = true;
      }
      if (p["name"] == "over_force_n") {
        EXPECT_EQ(p["rules"], nlohmann::json::array({"finite and > touch_force_n"}));
      }
    }
  }
  EXPECT_TRUE(found);
  const Outcome text = Run({"stages"});
  ASSERT_EQ(text.exit_code, 0) << text;
  EXPECT_TRUE(Contains(text.out, "gate_m: double = 0.005 [m]")) << text.out;
  EXPECT_TRUE(Contains(text.out, "(must be finite and > 0 m)")) << text.out;
  EXPECT_TRUE(Contains(text.out, "graph file sections:\n  publish: ")) << text.out;
  EXPECT_TRUE(Contains(text.out, "\n  record: ")) << text.out;
}

// ---- run -------------------------------------------------------------------------------

TEST_F(VtpipeTest, RunDemoForHalfASecondWritesStatsJson) {
  const fs::path stats = Path("stats.json");
  const Outcome o = Run({"run", DemoGraph(), "--duration", "0.5", "--stats-json", stats.string()});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 0) << o;
  ASSERT_TRUE(fs::exists(stats)) << o;
  const std::string json = ReadFile(stats);
  EXPECT_TRUE(Contains(json, "\"stages\":[")) << json;
  EXPECT_TRUE(Contains(json, "\"name\":\"left_array\"")) << json;
  EXPECT_TRUE(Contains(json, "\"name\":\"left_sink\"")) << json;
  EXPECT_TRUE(Contains(json, "\"edges\":[")) << json;
  EXPECT_TRUE(Contains(json, "\"failure\":null")) << json;
  EXPECT_TRUE(Contains(o.out, "left_array")) << o;  // the final table
}

TEST_F(VtpipeTest, RunStatsJsonParsesAndKeepsNamesThatNeedEscaping) {
  // A quote, a backslash, a tab and non-ASCII in the graph's and a stage's name.
  const std::string g = Graph("odd.yaml",
                              "name: \"odd \\\"graph\\\" \\\\ \\t \\u00e9\"\n"
                              "clock: simulated\n"
                              "stages:\n"
                              "  \"ar\\\"ray\\\\\": {kind: TactileSim, params: {rate_hz: 500}}\n"
                              "  sink: {kind: FrameSink}\n"
                              "connections:\n"
                              "  - {from: \"ar\\\"ray\\\\.frames\", to: sink.frames}\n");
  const fs::path stats = Path("stats.json");
  const Outcome o = Run({"run", g, "--frames", "20", "--stats-json", stats.string()});
  ASSERT_EQ(o.exit_code, 0) << o;
  const nlohmann::json j = nlohmann::json::parse(ReadFile(stats));
  EXPECT_EQ(j["graph"], "odd \"graph\" \\ \t \xc3\xa9");
  ASSERT_EQ(j["stages"].size(), 2u) << j;
  EXPECT_EQ(j["stages"][0]["name"], "ar\"ray\\");
  EXPECT_EQ(j["stages"][0]["processed"], 20) << j;
  EXPECT_TRUE(j["failure"].is_null());
  ASSERT_EQ(j["edges"].size(), 1u) << j;
  EXPECT_NE(j["edges"][0]["name"].get<std::string>().find("ar\"ray\\"), std::string::npos) << j;
}

TEST_F(VtpipeTest, RunFramesBoundsTheRun) {
  const std::string g = Graph("endless.yaml", kEndlessGraph);
  const fs::path stats = Path("stats.json");
  const Outcome o = Run({"run", g, "--frames", "100", "--stats-json", stats.string()});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 0) << o;
  const std::string json = ReadFile(stats);
  // The edge blocks, so the sink saw every one of the 100 frames.
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("name":"array"[^}]*"processed":100,)")))
      << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("name":"sink"[^}]*"processed":100,)"))) << json;
}

TEST_F(VtpipeTest, RunSimulatedDurationIsExact) {
  const std::string g =
      Graph("sim.yaml", std::regex_replace(std::string(kEndlessGraph),
                                           std::regex("clock: realtime"), "clock: simulated"));
  const fs::path stats = Path("stats.json");
  const Outcome o = Run({"run", g, "--duration", "1", "--stats-json", stats.string()});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 0) << o;
  const std::string json = ReadFile(stats);
  // 500 Hz for 1 s of simulated time, first frame at t = 0: 500 frames.
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("name":"sink"[^}]*"processed":500,)"))) << json;
}

TEST_F(VtpipeTest, RunBadGraphExits2) {
  const std::string g = Graph("bad.yaml", kBadGraph);
  const Outcome o = Run({"run", g, "--duration", "0.1"});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 2) << o;
  EXPECT_TRUE(Contains(o.err, g + ":5:11:")) << o;
  ExpectPositionedLines(o.err, g);
}

TEST_F(VtpipeTest, RunMissingGraphExits2) {
  const Outcome o = Run({"run", Path("nope.yaml").string(), "--duration", "0.1"});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 2) << o;
}

TEST_F(VtpipeTest, RunSetOutOfRangeExits2NamingTheField) {
  const Outcome o =
      Run({"run", DemoGraph(), "--duration", "0.1", "--set", "left_array.rate_hz=-5"});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 2) << o;
  EXPECT_TRUE(Contains(o.err, "left_array")) << o;
  EXPECT_TRUE(Contains(o.err, "rate_hz = -5")) << o;
  EXPECT_TRUE(Contains(o.err, "must be")) << o;  // the rule broken
}

TEST_F(VtpipeTest, SetErrorPointsAtTheOverrideNotTheGraphFile) {
  // The bad value comes from the command line, so the message should say so; it must not
  // blame line 1, column 1 of the graph file (a comment in demo.yaml).
  const std::string demo = DemoGraph();
  const Outcome o = Run({"validate", demo, "--set", "left_array.rate_hz=-5"});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 2) << o;
  EXPECT_FALSE(Contains(o.err, demo + ":1:1:")) << o;
  EXPECT_TRUE(Contains(o.err, "--set left_array.rate_hz=-5")) << o;
}

TEST_F(VtpipeTest, RunGoodSetOverrideIsApplied) {
  const std::string g =
      Graph("endless.yaml", std::regex_replace(std::string(kEndlessGraph),
                                               std::regex("clock: realtime"), "clock: simulated"));
  const fs::path stats = Path("stats.json");
  const Outcome o = Run(
      {"run", g, "--duration", "1", "--set", "array.rate_hz=250", "--stats-json", stats.string()});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 0) << o;
  EXPECT_TRUE(
      std::regex_search(ReadFile(stats), std::regex(R"("name":"sink"[^}]*"processed":250,)")))
      << ReadFile(stats);
}

TEST_F(VtpipeTest, StageFailureAtRunTimeExits1) {
  // The disk fills up mid-run: vtpipe runs under a file-size limit of 128 KiB (`ulimit -f
  // 256`, 512-byte blocks, with SIGXFSZ ignored so a write past it fails with EFBIG instead
  // of killing the process). The graph validates and starts (Record's file is created and
  // its header written), and ~2 MB of frames do not fit: the writer thread's write fails,
  // Record's next Process throws, and the executor reports the stage as failed.
  const fs::path log = Path("full.vtlog");
  const std::string g = Graph("disk_full.yaml",
                              "name: disk_full\n"
                              "clock: simulated\n"
                              "stages:\n"
                              "  array:\n"
                              "    kind: TactileSim\n"
                              "    params: {rows: 16, cols: 16, rate_hz: 1000}\n"
                              "  rec:\n"
                              "    kind: Record\n"
                              "    params: {path: " +
                                  log.string() +
                                  ", streams: [array.frames], types: [TactileFrame]}\n"
                                  "connections:\n"
                                  "  - {from: array.frames, to: rec.array.frames}\n");
  // Without the limit the same graph runs clean, so the failure below is the disk's.
  const Outcome ok = Run({"run", g, "--duration", "2"});
  ASSERT_TRUE(ok.ended) << ok;
  ASSERT_EQ(ok.exit_code, 0) << ok;
  ASSERT_GT(fs::file_size(log), std::uintmax_t{256 * 512}) << "the run must outgrow the limit";

  const fs::path stats = Path("stats.json");
  const Outcome o =
      Run({"run", g, "--duration", "2", "--stats-json", stats.string()}, std::chrono::seconds(30),
          {"/bin/sh", "-c", "trap '' XFSZ; ulimit -f 256; exec \"$0\" \"$@\""});
  ASSERT_TRUE(o.ended) << o;
  EXPECT_EQ(o.exit_code, 1) << o;
  EXPECT_EQ(o.signal, 0) << o;
  // stderr names the stage and says what failed.
  EXPECT_TRUE(
      Contains(o.err, "vtpipe: stage 'rec' failed: recording to " + log.string() + " failed: "))
      << o;
  EXPECT_TRUE(Contains(o.err, "write failed: " + std::string(std::strerror(EFBIG)))) << o;
  // The failure is in the stats too, and the file stopped at the limit.
  const std::string json = ReadFile(stats);
  EXPECT_TRUE(Contains(json, "\"failure\":{\"stage\":\"rec\",\"message\":\"recording to ")) << json;
  EXPECT_LE(fs::file_size(log), std::uintmax_t{256 * 512});
}

// ---- the command line ------------------------------------------------------------------

TEST_F(VtpipeTest, HelpExits0) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--help"},
                                               {"run", "--help"},
                                               {"validate", "--help"},
                                               {"stages", "--help"}}) {
    const Outcome o = Run(args);
    ASSERT_TRUE(o.ended) << o;
    EXPECT_EQ(o.exit_code, 0) << args.front() << " " << args.back() << "\n" << o;
    EXPECT_FALSE(o.out.empty()) << o;
  }
  EXPECT_TRUE(Contains(Run({"run", "--help"}).out, "--stats-json"));
}

TEST_F(VtpipeTest, UsageErrorsExit2) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{},
                                               {"bogus"},
                                               {"run"},
                                               {"validate"},
                                               {"run", DemoGraph(), "--duration", "-1"},
                                               {"run", DemoGraph(), "--no-such-flag"}}) {
    const Outcome o = Run(args);
    ASSERT_TRUE(o.ended) << o;
    EXPECT_EQ(o.exit_code, 2) << (args.empty() ? "(no args)" : args.front()) << "\n" << o;
  }
}

// ---- calibrate -------------------------------------------------------------------------

/// The number after `"key":` in `json`, or NaN.
double JsonNumber(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

TEST_F(VtpipeTest, CalibrateSimFitsTheScanGhostOnlyWhenAsked) {
  // A row-scanned array's ghost (3 %, one column back) on top of the symmetric 3 %: with
  // --scan-ghost both ratios come back near the truth and the file carries the one-sided
  // triplets; without, the ghost is folded into a biased symmetric ratio.
  const std::string file = Path("ghost.yaml").string();
  const Outcome with = Run({"calibrate", "--sim", "--set", "scan_ghost_ratio=0.03", "--scan-ghost",
                            "--json", "--out", file});
  ASSERT_TRUE(with.ended) << with;
  ASSERT_EQ(with.exit_code, 0) << with;
  EXPECT_NEAR(JsonNumber(with.out, "scan_ghost_ratio"), 0.03, 0.002) << with.out.substr(0, 300);
  EXPECT_NEAR(JsonNumber(with.out, "coupling_ratio"), 0.03, 0.002);
  EXPECT_EQ(JsonNumber(with.out, "true_scan_ghost_ratio"), 0.03);
  const nlohmann::json fit = nlohmann::json::parse(with.out);
  EXPECT_EQ(fit["true_scan_ghost_ratio"], 0.03);
  EXPECT_EQ(fit["scan_ghost_ratio"], JsonNumber(with.out, "scan_ghost_ratio"));
  EXPECT_TRUE(fit["sensor_id"].is_number_unsigned());
  EXPECT_TRUE(fit["converged"].is_boolean());
  EXPECT_TRUE(fit["dead"].is_array());
  const int rows = fit["rows"], cols = fit["cols"];
  ASSERT_EQ(fit["taxels"].size(), static_cast<std::size_t>(rows * cols));
  const nlohmann::json& last = fit["taxels"].back();
  EXPECT_EQ(last["index"], rows * cols - 1);
  EXPECT_EQ(last["row"], rows - 1);
  EXPECT_EQ(last["col"], cols - 1);
  for (const char* key : {"gain_counts_per_pa", "offset_counts", "drift_counts_per_s", "rms_counts",
                          "true_gain_counts_per_pa", "true_offset_counts"}) {
    EXPECT_TRUE(last[key].is_number()) << key << ": " << last;
  }
  std::ifstream in(file);
  const std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(Contains(yaml, "symmetric: false")) << yaml.substr(0, 400);

  const Outcome without = Run({"calibrate", "--sim", "--set", "scan_ghost_ratio=0.03", "--json"});
  ASSERT_EQ(without.exit_code, 0) << without;
  EXPECT_EQ(JsonNumber(without.out, "scan_ghost_ratio"), 0);
  EXPECT_GT(JsonNumber(without.out, "coupling_ratio"), 0.033);
}

TEST_F(VtpipeTest, CalibrateNeedsExactlyOneSource) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"calibrate"}, {"calibrate", "--sim", "--csv", "x.csv"}}) {
    const Outcome o = Run(args);
    ASSERT_TRUE(o.ended) << o;
    EXPECT_EQ(o.exit_code, 2) << o;
    EXPECT_TRUE(Contains(o.err, "exactly one of --sim and --csv")) << o;
  }
}

// ---- signals ---------------------------------------------------------------------------

class SignalTest : public VtpipeTest, public ::testing::WithParamInterface<int> {};

TEST_P(SignalTest, StopsDrainsAndExits0) {
  const int signal = GetParam();
  const std::string g = Graph("endless.yaml", kEndlessGraph);
  const fs::path stats = Path("stats.json");
  Child child({"run", g, "--refresh", "0.05", "--stats-json", stats.string()}, Path("out"),
              Path("err"));
  ASSERT_GT(child.pid(), 0);
  // The first stats table means the graph runs and the handlers are installed.
  auto shown = [&] {
    std::error_code ec;
    const auto size = fs::file_size(Path("out"), ec);
    return !ec && size > 0;
  };
  const auto started_by = Clock::now() + std::chrono::seconds(10);
  while (!shown() && Clock::now() < started_by) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(shown()) << "vtpipe showed nothing in 10 s\n" << child.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto sent = Clock::now();
  ASSERT_EQ(kill(child.pid(), signal), 0);
  const std::optional<int> status = child.Wait(std::chrono::seconds(5));
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
  std::printf("[   INFO   ] %s: exited %.1f ms after the signal\n", strsignal(signal), ms);
  ASSERT_TRUE(status) << "still running 5 s after " << strsignal(signal) << "; killed\n"
                      << child.err();
  ASSERT_TRUE(WIFEXITED(*status)) << "ended by signal " << WTERMSIG(*status) << "\n" << child.err();
  EXPECT_EQ(WEXITSTATUS(*status), 0) << child.err();
  EXPECT_TRUE(Contains(child.err(), "stopped by signal " + std::to_string(signal))) << child.err();
  // It flushed its stats: no failure, and the lossless edge was drained.
  const std::string json = ReadFile(stats);
  EXPECT_TRUE(Contains(json, "\"failure\":null")) << json;
  std::smatch pushed, popped;
  ASSERT_TRUE(std::regex_search(json, pushed, std::regex(R"("pushed":([0-9]+))"))) << json;
  ASSERT_TRUE(std::regex_search(json, popped, std::regex(R"("popped":([0-9]+))"))) << json;
  EXPECT_EQ(pushed[1], popped[1]) << json;
  EXPECT_GT(std::stoll(pushed[1]), 0) << json;
}

INSTANTIATE_TEST_SUITE_P(Signals, SignalTest, ::testing::Values(SIGINT, SIGTERM),
                         [](const auto& info) {
                           return std::string(info.param == SIGINT ? "SIGINT" : "SIGTERM");
                         });

}  // namespace
