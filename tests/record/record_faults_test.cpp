// The recorder at the edges: a path whose folders are missing (created) or cannot be
// created (the folder and the reason named), a full disk (/dev/full) and a file size
// limit (RLIMIT_FSIZE in a `vtpipe run` child, SIGXFSZ ignored) under both
// `on_write_error` policies, and what was written before the failure reading back. Real
// files, real processes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pipeline/config_error.h"
#include "record/log_reader.h"
#include "stages/record/record.h"
#include "stages/tactile/tactile_frame.h"
#include "tests/testing/child_process.h"
#include "tests/testing/stage_harness.h"
#include "tests/testing/temp_path.h"
#include "wire/wire_type.h"

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif
#ifndef VTP_SOURCE_DIR
#error "VTP_SOURCE_DIR must name the source tree"
#endif

namespace vtp {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

RecordParams FrameRecordParams(const std::string& path, const std::string& on_write_error) {
  RecordParams p;
  p.path = path;
  p.streams = {"left_array.frames"};
  p.types = {"TactileFrame"};
  p.on_write_error = on_write_error;
  return p;
}

void FeedFrames(testing::StageHarness& h, int count) {
  for (int i = 0; i < count; ++i) {
    h.SetTimeNs(1'000'000LL * i);
    TactileFrame f;
    f.rows = 2;
    f.cols = 2;
    f.values[0] = static_cast<float>(i);
    h.Feed<TactileFrame>("left_array.frames", f, 1'000'000LL * i);
    h.ProcessAll();
  }
}

/// What a reader gets back from `path`: the records' stamps, each checked to be a valid
/// TactileFrame, and the damage the reader reports.
struct ReadBack {
  std::vector<std::int64_t> stamps_ns;
  int invalid = 0;
  std::vector<record::LogDamage> damage;
};

ReadBack ReadFrames(const std::string& path) {
  ReadBack r;
  const std::unique_ptr<record::LogReader> reader = record::LogReader::Open(path);
  const io::WireType* wire = io::FindWireType("TactileFrame");
  record::LogRecord rec;
  while (reader->Next(rec)) {
    r.stamps_ns.push_back(rec.stamp_ns);
    if (rec.channel != 0 || !wire->Validate(rec.payload)) ++r.invalid;
  }
  r.damage = reader->damage();
  return r;
}

std::string StartError(Record& record) {
  testing::StageHarness h(record);
  try {
    h.Process();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "path");
    return e.what();
  }
  return "";
}

// ------------------------------------------------------------------ folders

TEST(RecordFaults, MissingFoldersOfThePathAreCreated) {
  const std::string root = testing::TempPath("folders");
  const std::string path = root + "/runs/today/run.vtlog";
  fs::remove_all(root);
  Record record(FrameRecordParams(path, "stop_graph"));
  testing::StageHarness h(record);
  FeedFrames(h, 5);
  record.Stop();
  EXPECT_TRUE(fs::is_directory(root + "/runs/today"));
  const ReadBack back = ReadFrames(path);
  EXPECT_EQ(back.stamps_ns.size(), 5u);
  EXPECT_EQ(back.invalid, 0);
  EXPECT_TRUE(back.damage.empty());
  fs::remove_all(root);
}

TEST(RecordFaults, AFolderThatCannotBeCreatedIsNamedWithTheReason) {
  // A regular file where a folder should be: ENOTDIR, whoever runs the test (root too).
  const std::string blocker = testing::TempPath("not_a_folder");
  std::ofstream(blocker) << "x";
  Record record(FrameRecordParams(blocker + "/sub/run.vtlog", "stop_recording"));
  const std::string error = StartError(record);
  EXPECT_THAT(error, HasSubstr("cannot create " + blocker + ": Not a directory")) << error;
  EXPECT_THAT(error, HasSubstr("left_array.frames")) << error;
  fs::remove(blocker);
}

// ------------------------------------------------------------------ full disk

TEST(RecordFaults, DevFullStopsTheGraphByDefaultNamingTheFileAndTheStream) {
  Record record(FrameRecordParams("/dev/full", "stop_graph"));
  const std::string error = StartError(record);
  EXPECT_THAT(error, HasSubstr("/dev/full")) << error;
  EXPECT_THAT(error, HasSubstr("left_array.frames")) << error;
  EXPECT_THAT(error, HasSubstr("No space left on device")) << error;
}

TEST(RecordFaults, DevFullWithStopRecordingCountsWhatFollowsAsLostAndGoesOn) {
  Record record(FrameRecordParams("/dev/full", "stop_recording"));
  testing::StageHarness h(record);
  FeedFrames(h, 10);  // Start and Process do not throw
  EXPECT_NO_THROW(record.Stop());
  EXPECT_EQ(record.write_errors(), 1u);
  EXPECT_EQ(record.lost(), 10u);
  EXPECT_EQ(record.records_written(), 0u);
  EXPECT_THAT(record.write_error(), HasSubstr("/dev/full"));
  EXPECT_THAT(record.write_error(), HasSubstr("No space left on device"));
}

// ------------------------------------------------------------------ file size limit

constexpr int kFrames = 3000;                   // ~1.1 KiB each: ~3.4 MB to record
constexpr long long kFileLimitBytes = 300'000;  // the first 1 MiB write is cut here

/// A simulated 16x16 array recorded, and calibrated by a stage that does not record.
std::string WriteGraph(const std::string& dir, const std::string& log,
                       const std::string& on_write_error) {
  const std::string path = dir + "/graph.yaml";
  std::ofstream(path)
      << "name: record_limit\n"
         "clock: simulated\n"
         "stages:\n"
         "  left_array:\n"
         "    kind: TactileSim\n"
         "    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1000, seed: 1}\n"
         "  left_calib:\n"
         "    kind: TaxelCalibration\n"
         "    params: {gain_pa_per_count: 10, tare_frames: 10}\n"
         "connections:\n"
         "  - {from: left_array.frames, to: left_calib.raw, overflow: block}\n"
         "record:\n"
         "  path: "
      << log << "\n  streams: [left_array.frames]\n  on_write_error: " << on_write_error << "\n";
  return path;
}

struct LimitedRun {
  testing::ChildResult result;
  std::string log;
  nlohmann::json stats;
};

LimitedRun RunWithFileSizeLimit(const std::string& on_write_error) {
  const std::string dir = testing::TempPath("limit_" + on_write_error);
  fs::remove_all(dir);
  fs::create_directories(dir);
  LimitedRun run;
  run.log = dir + "/out/run.vtlog";
  const std::string graph = WriteGraph(dir, run.log, on_write_error);
  testing::ChildOptions options;
  options.file_size_limit = kFileLimitBytes;
  run.result = testing::RunChild({VTPIPE_BINARY, "run", graph, "--frames", std::to_string(kFrames),
                                  "--stats-json", dir + "/stats.json"},
                                 dir + "/vtpipe", options);
  const std::string stats = testing::SlurpFile(dir + "/stats.json");
  if (!stats.empty()) run.stats = nlohmann::json::parse(stats);
  return run;
}

const nlohmann::json* StageStats(const nlohmann::json& stats, const std::string& name) {
  if (!stats.contains("stages")) return nullptr;
  for (const auto& s : stats["stages"]) {
    if (s["name"] == name) return &s;
  }
  return nullptr;
}

/// The records before the failure read back: all valid frames, in order, no gap; only
/// the tail (the record the limit cut) is damaged.
void ExpectTheRecordsBeforeTheFailureReadBack(const std::string& log) {
  ASSERT_TRUE(fs::exists(log));
  EXPECT_LE(static_cast<long long>(fs::file_size(log)), kFileLimitBytes);
  const ReadBack back = ReadFrames(log);
  ASSERT_GT(back.stamps_ns.size(), 100u);  // ~270 fit under the limit
  EXPECT_LT(back.stamps_ns.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(back.invalid, 0);
  for (std::size_t i = 0; i < back.stamps_ns.size(); ++i) {
    ASSERT_EQ(back.stamps_ns[i], static_cast<std::int64_t>(i) * 1'000'000) << "record " << i;
  }
  ASSERT_LE(back.damage.size(), 1u);
  if (!back.damage.empty()) {
    EXPECT_TRUE(back.damage[0].at_tail);
  }
  // And as a user reads it.
  const testing::ChildResult info =
      testing::RunChild({VTPIPE_BINARY, "log", "info", log}, log + ".info");
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("left_array.frames"));
  EXPECT_THAT(info.out, HasSubstr(" " + std::to_string(back.stamps_ns.size()) + " ")) << info.out;
}

TEST(RecordFaults, FileSizeLimitStopsTheRunNamingFileAndStreamAndTheRecordsBeforeReadBack) {
  const LimitedRun run = RunWithFileSizeLimit("stop_graph");
  EXPECT_EQ(run.result.exit_code, 1) << run.result.err;  // a stage failed
  EXPECT_THAT(run.result.err, HasSubstr("stage 'record' failed")) << run.result.err;
  EXPECT_THAT(run.result.err, HasSubstr("recording to " + run.log + " failed: ")) << run.result.err;
  EXPECT_THAT(run.result.err, HasSubstr("(stream left_array.frames)")) << run.result.err;
  EXPECT_THAT(run.result.err, HasSubstr("File too large")) << run.result.err;
  ASSERT_TRUE(run.stats.contains("failure")) << run.result.err;
  EXPECT_EQ(run.stats["failure"]["stage"], "record");
  ExpectTheRecordsBeforeTheFailureReadBack(run.log);
}

TEST(RecordFaults, FileSizeLimitWithStopRecordingLetsTheGraphFinish) {
  const LimitedRun run = RunWithFileSizeLimit("stop_recording");
  EXPECT_EQ(run.result.exit_code, 0) << run.result.err;
  EXPECT_THAT(run.result.err, HasSubstr("recording to " + run.log + " failed: ")) << run.result.err;
  EXPECT_THAT(run.result.err, HasSubstr("(stream left_array.frames)")) << run.result.err;
  EXPECT_THAT(run.result.err, HasSubstr("recording stopped, the graph goes on")) << run.result.err;
  ASSERT_TRUE(run.stats.contains("failure")) << run.result.err;
  EXPECT_TRUE(run.stats["failure"].is_null());
  const nlohmann::json* calib = StageStats(run.stats, "left_calib");
  const nlohmann::json* record = StageStats(run.stats, "record");
  ASSERT_NE(calib, nullptr);
  ASSERT_NE(record, nullptr);
  EXPECT_EQ((*calib)["processed"], kFrames);  // the rest of the graph saw every frame
  EXPECT_EQ((*record)["counters"]["write_errors"], 1);
  const std::uint64_t records = (*record)["counters"]["records"];
  const std::uint64_t lost = (*record)["counters"]["lost"];
  EXPECT_GT(lost, 0u);
  EXPECT_LE(records + lost, static_cast<std::uint64_t>(kFrames));
  ExpectTheRecordsBeforeTheFailureReadBack(run.log);
}

// ------------------------------------------------------------------ as a new user

// `vtpipe run graphs/seed_visuotactile_manipulation.yaml` from a fresh folder: its
// `record: path: runs/...` is relative to the working directory, whose `runs` folder
// does not exist yet; it is created and the recording lands there.
TEST(RecordFaults, TheSeedGraphRunsFromAnotherFolderAndRecordsIntoIt) {
  const std::string dir = testing::TempPath("new_user");
  fs::remove_all(dir);
  fs::create_directories(dir);
  testing::ChildOptions options;
  options.cwd = dir;
  options.env = {"VTP_DDS_DOMAIN=" + std::to_string(1 + ::getpid() % 230)};
  const testing::ChildResult r = testing::RunChild(
      {VTPIPE_BINARY, "run",
       std::string(VTP_SOURCE_DIR) + "/graphs/seed_visuotactile_manipulation.yaml", "--duration",
       "2"},
      testing::TempPath("new_user_vtpipe"), options);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("cannot create")));
  const std::string log = dir + "/runs/seed_visuotactile_manipulation.vtlog";
  ASSERT_TRUE(fs::exists(log)) << r.err;
  const std::unique_ptr<record::LogReader> reader = record::LogReader::Open(log);
  EXPECT_EQ(reader->header().channels.size(), 8u);
  record::LogRecord rec;
  int records = 0;
  while (reader->Next(rec)) ++records;
  EXPECT_GT(records, 100);  // 2 s at 250 Hz of several streams
  EXPECT_TRUE(reader->damage().empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vtp
