// `vtpipe log info` and `vtpipe log dump` as a user runs them: a child process on a
// recording made by the Record stage, its exit status and output.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stages/record/record.h"
#include "stages/tactile/tactile_frame.h"
#include "tests/testing/stage_harness.h"
#include "tests/testing/temp_path.h"

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif

namespace vtp {
namespace {

struct Result {
  int status = -1;
  std::string out;
  std::string err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Result Vtpipe(const std::string& args) {
  const std::string out = testing::TempPath("stdout"), err = testing::TempPath("stderr");
  const std::string command =
      std::string(VTPIPE_BINARY) + " " + args + " > '" + out + "' 2> '" + err + "'";
  const int raw = std::system(command.c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

std::string MakeLog() {
  const std::string path = testing::TempPath("cli.vtlog");
  RecordParams p;
  p.path = path;
  p.streams = {"left_array.frames", "left_slip.contacts"};
  p.types = {"TactileFrame", "ContactSet"};
  Record record(p);
  testing::StageHarness h(record);
  for (int i = 0; i < 30; ++i) {
    h.SetTimeNs(1'000'000LL * i);
    TactileFrame f;
    f.rows = 2;
    f.cols = 2;
    f.values[0] = float(i);
    h.Feed<TactileFrame>("left_array.frames", f, 1'000'000LL * i);
    if (i % 3 == 0) {
      ContactSet s;
      s.count = 1;
      s.contacts[0].force_n = 0.5;
      h.Feed<ContactSet>("left_slip.contacts", s, 1'000'000LL * i);
    }
    h.ProcessAll();
  }
  record.Stop();
  return path;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

TEST(LogCli, InfoListsStreamsCountsDurationSchemasAndDamage) {
  const std::string path = MakeLog();
  const Result r = Vtpipe("log info '" + path + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("format version 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duration  0.029000000 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left_array.frames"), std::string::npos);
  EXPECT_NE(r.out.find("vtp.v1.TactileFrame"), std::string::npos);
  EXPECT_NE(r.out.find("vtp.v1.ContactSet"), std::string::npos);
  EXPECT_NE(r.out.find(" 30 "), std::string::npos) << r.out;  // frames
  EXPECT_NE(r.out.find(" 10 "), std::string::npos) << r.out;  // contact sets
  EXPECT_NE(r.out.find("vtp/header.proto"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("damage    none"), std::string::npos) << r.out;

  // Flip one byte in the middle of the file: one damaged span, reported with its offset.
  std::string bytes = Slurp(path);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0xFF);
  const std::string damaged = testing::TempPath("damaged.vtlog");
  std::ofstream(damaged, std::ios::binary) << bytes;
  const Result d = Vtpipe("log info '" + damaged + "'");
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_NE(d.out.find("damage    1 span"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("record CRC mismatch"), std::string::npos) << d.out;
}

TEST(LogCli, DumpPrintsEveryRecordAsJsonWithTheFilesOwnSchemas) {
  const std::string path = MakeLog();
  const Result all = Vtpipe("log dump '" + path + "' --json");
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_EQ(Count(all.out, "\n"), 40);
  const Result contacts = Vtpipe("log dump '" + path + "' --stream left_slip.contacts --json");
  ASSERT_EQ(contacts.status, 0) << contacts.err;
  EXPECT_EQ(Count(contacts.out, "\n"), 10);
  EXPECT_EQ(Count(contacts.out, "\"stream\":\"left_slip.contacts\""), 10);
  EXPECT_NE(contacts.out.find("\"force_n\":0.5"), std::string::npos) << contacts.out;
  EXPECT_NE(contacts.out.find("\"stamp_ns\":3000000"), std::string::npos) << contacts.out;
  EXPECT_NE(contacts.out.find("\"source\":\"left_slip.contacts\""), std::string::npos);
  const Result text = Vtpipe("log dump '" + path + "' --stream left_array.frames");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_EQ(Count(text.out, "left_array.frames"), 60) << text.out;  // stream + header.source
}

TEST(LogCli, DumpJsonLinesParseAndAStreamNameNeedingEscapesRoundTrips) {
  // A quote, a backslash, a tab, a control character and non-ASCII in the stream name.
  const std::string odd = "we\"ird\\ \t\x01 \xc3\xa9.frames";
  const std::string path = testing::TempPath("odd.vtlog");
  {
    RecordParams p;
    p.path = path;
    p.streams = {odd};
    p.types = {"TactileFrame"};
    Record record(p);
    testing::StageHarness h(record);
    for (int i = 0; i < 3; ++i) {
      h.SetTimeNs(1'000'000LL * i);
      TactileFrame f;
      f.rows = 1;
      f.cols = 2;
      f.values[1] = 0.25f * float(i);
      h.Feed<TactileFrame>(odd, f, 1'000'000LL * i);
      h.ProcessAll();
    }
    record.Stop();
  }
  const Result r = Vtpipe("log dump '" + path + "' --json");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(line);
    std::vector<std::string> keys;
    for (const auto& item : j.items()) keys.push_back(item.key());
    EXPECT_EQ(keys, (std::vector<std::string>{"offset", "stream", "type", "stamp_ns", "bytes",
                                              "message"}))
        << line;
    EXPECT_EQ(j["stream"], odd) << line;
    EXPECT_EQ(j["type"], "vtp.v1.TactileFrame");
    EXPECT_EQ(j["stamp_ns"], 1'000'000LL * n);
    EXPECT_TRUE(j["offset"].is_number_unsigned());
    EXPECT_TRUE(j["bytes"].is_number_unsigned());
    ASSERT_TRUE(j["message"].is_object()) << line;
    EXPECT_EQ(j["message"]["header"]["source"], odd) << line;  // protobuf JSON, parsed
    ++n;
  }
  EXPECT_EQ(n, 3) << r.out;
}

TEST(LogCli, BadFilesAndStreamsAreClearErrors) {
  const std::string path = MakeLog();
  const Result missing = Vtpipe("log dump '" + path + "' --stream nope.out");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no stream 'nope.out'"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("left_array.frames"), std::string::npos) << missing.err;
  const std::string junk = testing::TempPath("junk.vtlog");
  std::ofstream(junk) << "this is not a log file at all";
  const Result bad = Vtpipe("log info '" + junk + "'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find(junk + ": offset 0: not a .vtlog file"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace vtp
