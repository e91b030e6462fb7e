// The .vtlog format: round trip, CRC-32C, and every kind of damage a reader must
// survive — a cut tail, flipped bytes, absurd lengths, wrong magic or version.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "record/crc32c.h"
#include "record/log_reader.h"
#include "record/log_writer.h"
#include "record/schema_set.h"
#include "tests/testing/temp_path.h"
#include "vtp/header.pb.h"

namespace vtp::record {
namespace {

std::vector<ChannelInfo> TwoChannels() {
  return {{0, "left_array.frames", "vtp.v1.Header"}, {7, "left_slip.contacts", "vtp.v1.Header"}};
}

std::string Payload(int i) {
  v1::Header h;
  h.set_seq(static_cast<std::uint64_t>(i));
  h.set_stamp_ns(1000LL * i);
  h.set_source("record " + std::to_string(i) + std::string(static_cast<std::size_t>(i % 50), 'x'));
  return h.SerializeAsString();
}

std::string DescriptorSet() { return BuildDescriptorSet({v1::Header::descriptor()}); }

/// Writes `n` records alternating between the two channels; returns the file's bytes.
std::string WriteFile(const std::string& path, int n, LogWriterOptions options = {}) {
  LogWriter w(path, DescriptorSet(), TwoChannels(), options);
  for (int i = 0; i < n; ++i) {
    w.Write(i % 2 ? 7 : 0, 1000LL * i, Payload(i));
  }
  w.Close();
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

struct Read {
  std::vector<std::int64_t> stamps;
  std::vector<std::uint64_t> offsets;
  std::vector<LogDamage> damage;
};

Read ReadAll(LogReader& reader) {
  Read r;
  LogRecord rec;
  while (reader.Next(rec)) {
    const int i = static_cast<int>(rec.stamp_ns / 1000);
    EXPECT_EQ(rec.payload, Payload(i)) << "record at offset " << rec.offset;
    EXPECT_EQ(rec.channel, i % 2 ? 7 : 0);
    r.stamps.push_back(rec.stamp_ns);
    r.offsets.push_back(rec.offset);
  }
  r.damage = reader.damage();
  return r;
}

TEST(Crc32c, KnownValueAndIncremental) {
  const std::string check = "123456789";
  EXPECT_EQ(Crc32c(0, check.data(), check.size()), 0xE3069283u);  // the standard check value
  EXPECT_EQ(Crc32c(Crc32c(0, check.data(), 4), check.data() + 4, 5), 0xE3069283u);
  EXPECT_EQ(Crc32c(0, "", 0), 0u);
}

TEST(LogFormat, RoundTripHeaderRecordsAndSchemas) {
  const std::string path = testing::TempPath("round.vtlog");
  const std::string bytes = WriteFile(path, 500, {.buffer_bytes = 4096});
  auto reader = LogReader::Open(path);
  EXPECT_EQ(reader->header().version, kFormatVersion);
  ASSERT_EQ(reader->header().channels.size(), 2u);
  EXPECT_EQ(reader->header().channels[1].id, 7);
  EXPECT_EQ(reader->header().channels[1].stream, "left_slip.contacts");
  EXPECT_EQ(reader->header().channels[1].type, "vtp.v1.Header");
  const Read r = ReadAll(*reader);
  ASSERT_EQ(r.stamps.size(), 500u);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(r.stamps[static_cast<std::size_t>(i)], 1000LL * i);
  EXPECT_TRUE(r.damage.empty());
  EXPECT_EQ(reader->file_bytes(), bytes.size());

  // The file's own schemas decode its payloads, with nothing compiled in.
  SchemaPool pool(reader->header().descriptor_set);
  const auto* type = pool.Find("vtp.v1.Header");
  ASSERT_NE(type, nullptr);
  EXPECT_NE(type, v1::Header::descriptor());
  std::string json, error;
  ASSERT_TRUE(pool.ToJson(*type, Payload(3), json, error)) << error;
  EXPECT_NE(json.find("\"seq\":\"3\""), std::string::npos) << json;
}

TEST(LogFormat, LayoutMatchesTheDocumentedOffsets) {
  const std::string path = testing::TempPath("layout.vtlog");
  const std::string bytes = WriteFile(path, 1);
  auto u16 = [&](std::size_t at) {
    return internal::GetLe<std::uint16_t>(reinterpret_cast<const unsigned char*>(bytes.data()) +
                                          at);
  };
  auto u32 = [&](std::size_t at) {
    return internal::GetLe<std::uint32_t>(reinterpret_cast<const unsigned char*>(bytes.data()) +
                                          at);
  };
  EXPECT_EQ(bytes.substr(0, 8), std::string("VTLOG\r\n\x1a", 8));
  EXPECT_EQ(u16(8), 1);
  const std::uint32_t header_bytes = u32(12);
  const std::uint32_t set_bytes = u32(16);
  EXPECT_EQ(u32(20 + set_bytes), 2u);  // channel_count
  EXPECT_EQ(Crc32c(0, bytes.data(), header_bytes - 4), u32(header_bytes - 4));
  const std::size_t r = header_bytes;
  EXPECT_EQ(bytes.substr(r, 4), std::string("\xA5VTR", 4));
  EXPECT_EQ(u16(r + 4), 0);
  EXPECT_EQ(u32(r + 16), Payload(0).size());
  std::uint32_t crc = Crc32c(0, bytes.data() + r + 4, 16);
  crc = Crc32c(crc, bytes.data() + r + 24, Payload(0).size());
  EXPECT_EQ(u32(r + 20), crc);
  EXPECT_EQ(bytes.size(), r + 24 + Payload(0).size());
}

TEST(LogFormat, PayloadLargerThanTheBufferRoundTrips) {
  const std::string path = testing::TempPath("big.vtlog");
  {
    LogWriter w(path, "", {{1, "s.p", "t"}}, {.buffer_bytes = 4096});
    w.Write(1, 5, std::string(100'000, 'a'));
    w.Write(1, 6, "b");
  }
  auto reader = LogReader::Open(path);
  LogRecord rec;
  ASSERT_TRUE(reader->Next(rec));
  EXPECT_EQ(rec.payload, std::string(100'000, 'a'));
  ASSERT_TRUE(reader->Next(rec));
  EXPECT_EQ(rec.payload, "b");
  EXPECT_FALSE(reader->Next(rec));
}

TEST(LogFormat, EveryCutGivesBackEveryCompleteRecordAndReportsTheTail) {
  const std::string path = testing::TempPath("cut.vtlog");
  const std::string bytes = WriteFile(path, 20);
  auto full = LogReader::Open(path);
  const Read all = ReadAll(*full);
  ASSERT_EQ(all.stamps.size(), 20u);
  const std::uint64_t header = full->header().bytes;
  for (std::size_t cut = header; cut < bytes.size(); ++cut) {
    const std::string part = bytes.substr(0, cut);
    auto reader = LogReader::FromBytes("cut", part);
    const Read r = ReadAll(*reader);
    std::size_t complete = 0;
    while (complete < all.offsets.size() &&
           (complete + 1 < all.offsets.size() ? all.offsets[complete + 1] : bytes.size()) <= cut) {
      ++complete;
    }
    ASSERT_EQ(r.stamps.size(), complete) << "cut at " << cut;
    const std::uint64_t boundary = complete < all.offsets.size() ? all.offsets[complete] : cut;
    if (cut == boundary) {
      EXPECT_TRUE(r.damage.empty()) << "cut at " << cut;
    } else {
      ASSERT_EQ(r.damage.size(), 1u) << "cut at " << cut;
      EXPECT_TRUE(r.damage[0].at_tail);
      EXPECT_EQ(r.damage[0].offset, boundary);
      EXPECT_EQ(r.damage[0].bytes, cut - boundary);
    }
  }
}

TEST(LogFormat, FlippedBytesFailTheCrcAndOnlyThatRecordIsSkipped) {
  const std::string path = testing::TempPath("flip.vtlog");
  const std::string bytes = WriteFile(path, 30);
  auto clean = LogReader::Open(path);
  const Read all = ReadAll(*clean);
  const std::size_t victim = 11;
  const std::size_t at = all.offsets[victim];
  // A payload byte, the stamp, the length (small and huge), the sync marker.
  for (std::size_t field :
       {std::size_t{30}, std::size_t{9}, std::size_t{16}, std::size_t{19}, std::size_t{1}}) {
    std::string damaged = bytes;
    damaged[at + field] = static_cast<char>(damaged[at + field] ^ 0x5A);
    auto reader = LogReader::FromBytes("flipped", damaged);
    const Read r = ReadAll(*reader);
    ASSERT_EQ(r.stamps.size(), 29u) << "flipped byte " << field;
    EXPECT_EQ(std::count(r.stamps.begin(), r.stamps.end(), 1000LL * victim), 0);
    EXPECT_EQ(r.stamps.back(), 29000);
    ASSERT_EQ(r.damage.size(), 1u);
    EXPECT_EQ(r.damage[0].offset, at);
    EXPECT_EQ(r.damage[0].bytes, all.offsets[victim + 1] - at);
    EXPECT_FALSE(r.damage[0].at_tail);
    EXPECT_NE(r.damage[0].reason.find("skipped"), std::string::npos) << r.damage[0].reason;
  }
}

TEST(LogFormat, AbsurdLengthIsDamageNotAnAllocation) {
  const std::string path = testing::TempPath("absurd.vtlog");
  std::string bytes = WriteFile(path, 3);
  auto clean = LogReader::Open(path);
  const Read all = ReadAll(*clean);
  for (std::uint32_t len : {0xFFFFFFF0u, kMaxPayloadBytes, kMaxPayloadBytes + 1}) {
    std::string damaged = bytes;
    internal::PutLe(reinterpret_cast<unsigned char*>(damaged.data()) + all.offsets[1] + 16, len);
    auto reader = LogReader::FromBytes("absurd", damaged);
    const Read r = ReadAll(*reader);
    EXPECT_EQ(r.stamps, (std::vector<std::int64_t>{0, 2000}));
    ASSERT_EQ(r.damage.size(), 1u);
  }
}

TEST(LogFormat, WrongMagicVersionOrHeaderAreClearErrors) {
  const std::string path = testing::TempPath("bad.vtlog");
  const std::string bytes = WriteFile(path, 2);
  auto error_of = [&](const std::string& b) -> std::string {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
    try {
      LogReader::Open(path);
    } catch (const LogError& e) {
      EXPECT_EQ(e.file(), path);
      return e.what();
    }
    return "no error";
  };
  std::string m = bytes;
  m[0] = 'X';
  EXPECT_EQ(error_of(m).find(path + ": offset 0: not a .vtlog file"), 0u) << error_of(m);
  std::string v = bytes;
  v[8] = 2;
  EXPECT_NE(error_of(v).find("offset 8: format version 2 is not supported"), std::string::npos)
      << error_of(v);
  std::string h = bytes;
  h[22] = static_cast<char>(h[22] ^ 1);  // inside the descriptor set
  EXPECT_NE(error_of(h).find("header CRC mismatch"), std::string::npos) << error_of(h);
  EXPECT_NE(error_of(bytes.substr(0, 30)).find("header cut short"), std::string::npos);
  EXPECT_NE(error_of("").find("too short"), std::string::npos);
  try {
    LogReader::Open(path + ".missing");
    ADD_FAILURE() << "opened a missing file";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

// A writer process killed with SIGKILL while it writes: every complete record before
// the cut comes back, the cut one is the reported tail.
TEST(LogFormat, WriterKilledMidWriteLeavesAReadableFile) {
  const std::string path = testing::TempPath("killed.vtlog");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    LogWriter w(path, DescriptorSet(), TwoChannels(), {.buffer_bytes = 4096});
    for (int i = 0;; ++i) w.Write(i % 2 ? 7 : 0, 1000LL * i, Payload(i));
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until &&
         (!std::filesystem::exists(path) || std::filesystem::file_size(path) < 300'000)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  auto reader = LogReader::Open(path);
  const Read r = ReadAll(*reader);
  ASSERT_GT(r.stamps.size(), 1000u);
  for (std::size_t i = 0; i < r.stamps.size(); ++i) {
    ASSERT_EQ(r.stamps[i], 1000LL * static_cast<std::int64_t>(i));
  }
  // Writes are whole 4 KiB buffers, so the file ends mid-record unless a record ends
  // exactly on a buffer boundary.
  const std::uint64_t end_of_last =
      r.offsets.back() + kRecordHeaderBytes + Payload(static_cast<int>(r.stamps.size()) - 1).size();
  if (end_of_last == reader->file_bytes()) {
    EXPECT_TRUE(r.damage.empty());
  } else {
    ASSERT_EQ(r.damage.size(), 1u);
    EXPECT_TRUE(r.damage[0].at_tail);
    EXPECT_EQ(r.damage[0].offset, end_of_last);
    EXPECT_EQ(r.damage[0].offset + r.damage[0].bytes, reader->file_bytes());
    EXPECT_NE(r.damage[0].reason.find("cut short"), std::string::npos) << r.damage[0].reason;
  }
}

}  // namespace
}  // namespace vtp::record
