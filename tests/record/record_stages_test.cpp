// Record and Replay: lossless recording under `block` with a writer slower than the
// graph, pacing by recorded timestamps under the simulated clock, and the bit-for-bit
// test — contacts computed from replayed raw frames equal the recorded ones byte for
// byte.

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/params.h"
#include "record/log_reader.h"
#include "stages/builtin_catalog.h"
#include "stages/record/record.h"
#include "stages/record/replay.h"
#include "stages/tactile/tactile_frame.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"
#include "tests/testing/temp_path.h"
#include "vtp/tactile.pb.h"
#include "wire/wire_type.h"

namespace vtp {
namespace {

struct Rec {
  std::int64_t stamp_ns;
  std::string payload;
};

/// Every record of `path` by stream name, checking the file has no damage.
std::map<std::string, std::vector<Rec>> ReadLog(const std::string& path) {
  auto reader = record::LogReader::Open(path);
  std::map<std::string, std::vector<Rec>> out;
  record::LogRecord r;
  while (reader->Next(r)) {
    const record::ChannelInfo* c = reader->header().FindChannel(r.channel);
    EXPECT_NE(c, nullptr);
    if (c) out[c->stream].push_back({r.stamp_ns, std::string(r.payload)});
  }
  EXPECT_TRUE(reader->damage().empty()) << path;
  return out;
}

TactileFrame Frame(int i) {
  TactileFrame f;
  f.sensor_id = 3;
  f.rows = 16;
  f.cols = 16;
  f.pitch_m = 0.005;
  for (int k = 0; k < f.size(); ++k) f.values[static_cast<std::size_t>(k)] = float(i * 1000 + k);
  return f;
}

std::unique_ptr<Graph> Load(const std::string& text) {
  try {
    return Graph::FromText(text, "test.yaml", BuiltinCatalog());
  } catch (const ConfigError& e) {
    ADD_FAILURE() << e.what();
    return nullptr;
  }
}

void RunToEnd(Graph& graph, std::int64_t frames) {
  Executor executor(graph, RunOptions{0, frames, false, 32});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(30'000'000'000)) << "the run did not end";
  executor.Join();
  ASSERT_FALSE(executor.failure())
      << executor.failure()->stage << ": " << executor.failure()->message;
}

TEST(Record, PrototypeWithDefaultsHasNoPortsAndParamsAreChecked) {
  const KindInfo* kind = BuiltinCatalog().Find("Record");
  ASSERT_NE(kind, nullptr);
  EXPECT_TRUE(kind->ports.empty());
  RecordParams p;
  p.path = "x.vtlog";
  p.streams = {"a.frames"};
  EXPECT_CONFIG_ERROR(ValidateParams(p), "types",
                      "types = 0: needs one type per stream");  // no type for the stream
  p.types = {"NoSuchType"};
  try {
    ValidateParams(p);
    ADD_FAILURE() << "accepted an unknown type";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ContactSet"), std::string::npos) << e.what();
  }
  p.types = {"TactileFrame"};
  p.policy = "sometimes";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "policy",
                      "policy = \"sometimes\": must be one of: block, drop");
  p.policy = "block";
  p.ring_bytes = 4095;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "ring_bytes",
                      "ring_bytes = 4095: must be in [4096, 4294967296]");
  p.ring_bytes = 8 << 20;
  p.fsync = "always";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "fsync",
                      "fsync = \"always\": must be one of: close, flush, never");
  p.fsync = "close";
  ValidateParams(p);
  Record r(p);
  ASSERT_EQ(r.inputs().size(), 1u);
  EXPECT_EQ(r.inputs()[0]->name(), "a.frames");
  EXPECT_EQ(r.inputs()[0]->type_name(), "TactileFrame");
}

// A 4 KiB ring (about three frames) and an fdatasync every time it runs dry: the writer
// is far slower than the graph thread, which must wait — and nothing may be lost.
TEST(Record, BlockIsLosslessWithASlowWriterAndCountsTheStalls) {
  const std::string path = testing::TempPath("slow.vtlog");
  RecordParams p;
  p.path = path;
  p.streams = {"left_array.frames", "left_slip.contacts"};
  p.types = {"TactileFrame", "ContactSet"};
  p.ring_bytes = 4096;
  p.fsync = "flush";
  ValidateParams(p);
  Record record(p);
  testing::StageHarness h(record);
  constexpr int kFrames = 600;
  for (int i = 0; i < kFrames; ++i) {
    h.SetTimeNs(1'000'000LL * i);
    h.Feed<TactileFrame>("left_array.frames", Frame(i), 1'000'000LL * i - 7);
    if (i % 3 == 0) {
      ContactSet s;
      s.count = 1;
      s.contacts[0].force_n = i;
      h.Feed<ContactSet>("left_slip.contacts", s, 1'000'000LL * i);
    }
    h.ProcessAll();
  }
  record.Stop();
  EXPECT_EQ(record.records_written(), kFrames + kFrames / 3);
  EXPECT_EQ(record.dropped(), 0u);
  EXPECT_GT(record.stalls(), 0u) << "the writer kept up: the test did not exercise blocking";
  EXPECT_GT(record.stall_ns(), 0u);

  const auto log = ReadLog(path);
  ASSERT_EQ(log.at("left_array.frames").size(), static_cast<std::size_t>(kFrames));
  ASSERT_EQ(log.at("left_slip.contacts").size(), static_cast<std::size_t>(kFrames / 3));
  for (int i = 0; i < kFrames; ++i) {
    const Rec& r = log.at("left_array.frames")[static_cast<std::size_t>(i)];
    EXPECT_EQ(r.stamp_ns, 1'000'000LL * i);
    v1::TactileFrame m;
    ASSERT_TRUE(m.ParseFromString(r.payload));
    EXPECT_EQ(m.header().seq(), static_cast<std::uint64_t>(i));
    EXPECT_EQ(m.header().origin_ns(), 1'000'000LL * i - 7);
    EXPECT_EQ(m.header().source(), "left_array.frames");
  }
  std::map<std::string, std::uint64_t> counters;
  for (const auto& c : record.ExtraCounters()) counters[std::string(c.name)] = c.value;
  EXPECT_EQ(counters["records"], kFrames + kFrames / 3);
  EXPECT_EQ(counters["bytes"], record::LogReader::Open(path)->file_bytes());
  EXPECT_EQ(counters["stalls"], record.stalls());
}

TEST(Record, DropPolicyAccountsForEveryMessage) {
  const std::string path = testing::TempPath("drop.vtlog");
  RecordParams p;
  p.path = path;
  p.streams = {"a.frames"};
  p.types = {"TactileFrame"};
  p.ring_bytes = 4096;
  p.policy = "drop";
  p.fsync = "flush";
  Record record(p);
  testing::StageHarness h(record);
  for (int i = 0; i < 400; ++i) {
    h.Feed<TactileFrame>("a.frames", Frame(i));
    h.ProcessAll();
  }
  record.Stop();
  EXPECT_EQ(record.records_written() + record.dropped(), 400u);
  EXPECT_EQ(record.stalls(), 0u);
  const auto log = ReadLog(path);
  EXPECT_EQ(log.at("a.frames").size(), record.records_written());
}

TEST(Record, UnwritablePathIsAConfigErrorAtStart) {
  // Missing folders are created, so the unwritable path is under a regular file.
  const std::string file = testing::TempPath("plain_file");
  std::ofstream(file) << "x";
  RecordParams p;
  p.path = file + "/x.vtlog";
  Record record(p);
  record.set_name("rec");
  SimulatedClock clock;
  record.set_clock(&clock);
  try {
    record.Start();
    ADD_FAILURE() << "started";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "path");
    EXPECT_NE(std::string(e.what()).find("cannot create " + file + ": Not a directory"),
              std::string::npos)
        << e.what();
  }
}

/// A recording with irregular stamps on two streams, made through the Record stage.
std::string MakeIrregularLog() {
  const std::string path = testing::TempPath("irregular.vtlog");
  RecordParams p;
  p.path = path;
  p.streams = {"sim.frames", "feat.contacts"};
  p.types = {"TactileFrame", "ContactSet"};
  Record record(p);
  testing::StageHarness h(record);
  const std::int64_t stamps[] = {5'000, 5'500, 9'000, 9'000, 9'001, 20'000};
  for (int i = 0; i < 6; ++i) {
    h.SetTimeNs(stamps[i]);
    if (i % 2 == 0) {
      h.Feed<TactileFrame>("sim.frames", Frame(i), stamps[i] - 100);
    } else {
      ContactSet s;
      s.count = 1;
      s.contacts[0].id = i;
      h.Feed<ContactSet>("feat.contacts", s, stamps[i] - 100);
    }
    h.ProcessAll();
  }
  record.Stop();
  return path;
}

TEST(Replay, EmitsAtRecordedTimesScaledBySpeedWithRecordedOrigins) {
  const std::string path = MakeIrregularLog();
  ReplayParams p;
  p.path = path;
  p.streams = {"sim.frames", "feat.contacts"};
  p.types = {"TactileFrame", "ContactSet"};
  p.speed = 2;
  Replay replay(p);
  testing::StageHarness h(replay);
  h.Watch<TactileFrame>("sim.frames");
  h.Watch<ContactSet>("feat.contacts");
  h.SetTimeNs(1'000'000);
  replay.Start();
  const std::int64_t stamps[] = {5'000, 5'500, 9'000, 9'000, 9'001, 20'000};
  for (int i = 0; i < 6; ++i) {
    const std::int64_t due = 1'000'000 + (stamps[i] - 5'000) / 2;
    ASSERT_NEAR(static_cast<double>(replay.NextDeadlineNs()), static_cast<double>(due), 1.0);
    EXPECT_FALSE(replay.end_of_stream());
    h.SetTimeNs(replay.NextDeadlineNs());
    replay.Process();
  }
  EXPECT_TRUE(replay.end_of_stream());
  const auto frames = h.Drain<TactileFrame>("sim.frames");
  const auto contacts = h.Drain<ContactSet>("feat.contacts");
  ASSERT_EQ(frames.size(), 3u);
  ASSERT_EQ(contacts.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const auto& f = frames[static_cast<std::size_t>(k)];
    EXPECT_EQ(f.origin_ns, stamps[2 * k] - 100);
    EXPECT_NEAR(static_cast<double>(f.stamp_ns), 1'000'000.0 + (stamps[2 * k] - 5'000) / 2.0, 1);
    EXPECT_EQ(f.payload.values[5], float(2 * k * 1000 + 5));
    EXPECT_EQ(contacts[static_cast<std::size_t>(k)].payload.contacts[0].id, 2 * k + 1);
  }
  EXPECT_EQ(replay.records_played(), 6u);
}

TEST(Replay, StartNamesWhatTheFileHoldsWhenAStreamIsMissingOrMistyped) {
  const std::string path = MakeIrregularLog();
  auto start_error = [&](std::vector<std::string> streams, std::vector<std::string> types) {
    ReplayParams p;
    p.path = path;
    p.streams = std::move(streams);
    p.types = std::move(types);
    Replay replay(p);
    testing::StageHarness h(replay);
    try {
      replay.Start();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(start_error({"nope.frames"}, {"TactileFrame"}).find("sim.frames (vtp.v1.TactileFrame)"),
            std::string::npos);
  EXPECT_NE(start_error({"sim.frames"}, {"ContactSet"}).find("as vtp.v1.TactileFrame"),
            std::string::npos);
  ReplayParams p;
  p.path = path + ".missing";
  Replay replay(p);
  testing::StageHarness h(replay);
  EXPECT_THROW(replay.Start(), ConfigError);
}

// Replay → Record in a graph under `clock: simulated`: the executor paces the source by
// the recorded stamps (halved by speed 2), seen in the stamps of the re-recording.
TEST(Replay, GraphUnderSimulatedClockFollowsRecordedStamps) {
  const std::string in = MakeIrregularLog();
  const std::string out = testing::TempPath("again.vtlog");
  auto graph = Load(
      "name: replay_pacing\nclock: simulated\nstages:\n"
      "  play:\n    kind: Replay\n    params: {path: \"" +
      in +
      "\", streams: [sim.frames, feat.contacts], types: [TactileFrame, ContactSet], "
      "speed: 2}\n"
      "  rec:\n    kind: Record\n    params: {path: \"" +
      out +
      "\", streams: [sim.frames, feat.contacts], types: [TactileFrame, ContactSet]}\n"
      "connections:\n"
      "  - {from: play.sim.frames, to: rec.sim.frames}\n"
      "  - {from: play.feat.contacts, to: rec.feat.contacts}\n");
  ASSERT_NE(graph, nullptr);
  RunToEnd(*graph, 0);
  const auto log = ReadLog(out);
  // (stamp - 5000) / 2, rounded to the nearest ns.
  const std::vector<std::int64_t> want_frames = {0, 2'000, 2'001};
  const std::vector<std::int64_t> want_contacts = {250, 2'000, 7'500};
  std::vector<std::int64_t> frames, contacts;
  for (const Rec& r : log.at("sim.frames")) frames.push_back(r.stamp_ns);
  for (const Rec& r : log.at("feat.contacts")) contacts.push_back(r.stamp_ns);
  EXPECT_EQ(frames, want_frames);
  EXPECT_EQ(contacts, want_contacts);
}

const std::string kChainStages =
    "  left_calib:\n"
    "    kind: TaxelCalibration\n"
    "    params: {gain_pa_per_count: 10, tare_frames: 10, crosstalk_ratio: 0.03}\n"
    "  left_contacts:\n"
    "    kind: ContactFeatures\n"
    "    params: {threshold_pa: 150}\n";

/// A simulated run recording its raw frames and contacts through the graph file's
/// `record:` section.
std::string RecordingGraph(const std::string& path) {
  return "name: record_run\nclock: simulated\nstages:\n"
         "  left_array:\n"
         "    kind: TactileSim\n"
         "    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1000, seed: 7,\n"
         "             peak_force_n: 1.2, motion: stick_slip, ramp_s: 0.1, onset_s: 0.05,\n"
         "             speed_m_s: 0.02, distance_m: 0.02}\n" +
         kChainStages +
         "connections:\n"
         "  - {from: left_array.frames, to: left_calib.raw, capacity: 64, overflow: block}\n"
         "  - {from: left_calib.frames, to: left_contacts.frames}\n"
         "record:\n  path: \"" +
         path + "\"\n  streams: [left_array.frames, left_contacts.contacts]\n";
}

/// The same downstream stages fed by a Replay of the raw frames, recording the contacts.
std::string ReplayGraph(const std::string& in, const std::string& out, const std::string& clock) {
  return "name: replay_run\nclock: " + clock +
         "\nstages:\n"
         "  left_array:\n    kind: Replay\n    params: {path: \"" +
         in + "\", streams: [left_array.frames], types: [TactileFrame]}\n" + kChainStages +
         "connections:\n"
         "  - {from: left_array.left_array.frames, to: left_calib.raw, capacity: 64, overflow: "
         "block}\n"
         "  - {from: left_calib.frames, to: left_contacts.frames}\n"
         "record: {path: \"" +
         out + "\", streams: [left_contacts.contacts]}\n";
}

void ExpectSameContacts(const std::string& original, const std::string& replayed) {
  const auto first = ReadLog(original);
  const auto second = ReadLog(replayed);
  ASSERT_EQ(first.at("left_array.frames").size(), 400u);
  const auto& want = first.at("left_contacts.contacts");
  const auto& got = second.at("left_contacts.contacts");
  ASSERT_EQ(want.size(), 400u - 10u);  // TaxelCalibration emits nothing while it tares
  ASSERT_EQ(got.size(), want.size());
  std::size_t with_contact = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].stamp_ns, want[i].stamp_ns) << "contact set " << i;
    ASSERT_EQ(got[i].payload, want[i].payload) << "contact set " << i << " differs";
    v1::ContactSet m;
    ASSERT_TRUE(m.ParseFromString(want[i].payload));
    with_contact += m.contacts_size() > 0;
  }
  // The comparison means something only if the run had contacts in it.
  EXPECT_GT(with_contact, 100u);
}

// The bit-for-bit test: record a simulated run's raw frames and contacts, replay the raw
// frames through the same downstream stages, compare the contacts byte for byte (header
// seq, stamps, origins and source included).
TEST(Replay, ReplayingRawFramesReproducesTheRecordedContactsBitForBit) {
  const std::string original = testing::TempPath("original.vtlog");
  auto a = Load(RecordingGraph(original));
  ASSERT_NE(a, nullptr);
  RunToEnd(*a, 400);
  for (const std::string clock : {"simulated", "replay"}) {
    SCOPED_TRACE("clock: " + clock);
    const std::string replayed = testing::TempPath("replayed_" + clock + ".vtlog");
    auto b = Load(ReplayGraph(original, replayed, clock));
    ASSERT_NE(b, nullptr);
    RunToEnd(*b, 0);
    ExpectSameContacts(original, replayed);
  }
}

// Under `clock: replay` the graph clock is the recording's: it starts at the first
// recorded stamp (not 0) and emits each record at its own stamp; speed is ignored.
TEST(Replay, ReplayClockStartsAtTheFirstRecordedStamp) {
  const std::string in = MakeIrregularLog();
  const std::string out = testing::TempPath("again.vtlog");
  auto graph = Load(
      "name: replay_clock\nclock: replay\nstages:\n"
      "  play:\n    kind: Replay\n    params: {path: \"" +
      in +
      "\", streams: [sim.frames, feat.contacts], types: [TactileFrame, ContactSet], "
      "speed: 3}\n"
      "connections: []\n"
      "record: {path: \"" +
      out + "\", streams: [play.sim.frames, play.feat.contacts]}\n");
  ASSERT_NE(graph, nullptr);
  RunToEnd(*graph, 0);
  const auto log = ReadLog(out);
  std::vector<std::int64_t> frames, contacts;
  for (const Rec& r : log.at("play.sim.frames")) frames.push_back(r.stamp_ns);
  for (const Rec& r : log.at("play.feat.contacts")) contacts.push_back(r.stamp_ns);
  EXPECT_EQ(frames, (std::vector<std::int64_t>{5'000, 9'000, 9'001}));
  EXPECT_EQ(contacts, (std::vector<std::int64_t>{5'500, 9'000, 20'000}));
}

}  // namespace
}  // namespace vtp
