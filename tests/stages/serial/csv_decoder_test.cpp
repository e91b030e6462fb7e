// CsvDecoder: separators, CR LF, the device time column, any cut of the stream, and
// every kind of bad line counted, never emitted; MakeFrameDecoder's protocols.

#include "stages/serial/csv_decoder.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "stages/serial/decoder_factory.h"

namespace vtp::serial {
namespace {

struct Decoded {
  std::vector<std::vector<float>> frames;
  std::vector<std::uint64_t> ticks;
};

Decoded FeedText(CsvDecoder& d, const std::string& text, std::size_t cut = 0) {
  Decoded out;
  auto on_frame = [&out](const DecodedFrame& f) {
    out.frames.emplace_back(f.values.begin(), f.values.begin() + f.rows * f.cols);
    out.ticks.push_back(f.has_device_time ? f.device_time_ticks : ~std::uint64_t{0});
  };
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(text.data());
  const std::size_t step = cut == 0 ? text.size() : cut;
  for (std::size_t i = 0; i < text.size(); i += step) {
    d.Feed({bytes + i, std::min(step, text.size() - i)}, on_frame);
  }
  return out;
}

CsvDecoder Make2x2(bool time_column = false, int max_line_bytes = 256) {
  return CsvDecoder({.rows = 2,
                     .cols = 2,
                     .device_time_column = time_column,
                     .device_ticks_per_s = 1e6,
                     .max_line_bytes = max_line_bytes});
}

TEST(CsvDecoder, SeparatorsLineEndsAndNumbers) {
  CsvDecoder d = Make2x2();
  const Decoded out = FeedText(d,
                               "1,2,3,4\n"
                               "5 6\t7  8\r\n"
                               "9, 10 ,11 , 12,\r\n"  // spaces round commas, trailing comma
                               "\r\n   \n"            // blank lines: ignored
                               "-1.5,+2e3,0.25,4095\n");
  ASSERT_EQ(out.frames.size(), 4u);
  EXPECT_EQ(out.frames[0], (std::vector<float>{1, 2, 3, 4}));
  EXPECT_EQ(out.frames[1], (std::vector<float>{5, 6, 7, 8}));
  EXPECT_EQ(out.frames[2], (std::vector<float>{9, 10, 11, 12}));
  EXPECT_EQ(out.frames[3], (std::vector<float>{-1.5f, 2000, 0.25f, 4095}));
  EXPECT_EQ(d.counts().frames, 4u);
  EXPECT_EQ(d.counts().bad(), 0u);
  EXPECT_EQ(d.device_ticks_per_s(), 0);
}

TEST(CsvDecoder, AnyCutOfTheStreamGivesTheSameFrames) {
  std::string text;
  for (int i = 0; i < 50; ++i) {
    text += std::to_string(i) + "," + std::to_string(i + 1) + ",7,8\r\n";
  }
  for (std::size_t cut : {1u, 2u, 3u, 7u, 64u}) {
    CsvDecoder d = Make2x2();
    const Decoded out = FeedText(d, text, cut);
    ASSERT_EQ(out.frames.size(), 50u) << "cut " << cut;
    for (int i = 0; i < 50; ++i) EXPECT_EQ(out.frames[i][0], i);
  }
}

TEST(CsvDecoder, DeviceTimeColumn) {
  CsvDecoder d = Make2x2(true);
  const Decoded out = FeedText(d, "123456,1,2,3,4\n18446744073709551615 5 6 7 8\n1.5,1,2,3,4\n");
  ASSERT_EQ(out.frames.size(), 2u);
  EXPECT_EQ(out.ticks[0], 123456u);
  EXPECT_EQ(out.ticks[1], 18446744073709551615u);
  EXPECT_EQ(out.frames[1], (std::vector<float>{5, 6, 7, 8}));
  EXPECT_EQ(d.counts().bad_value, 1u);  // ticks must be an integer
  EXPECT_EQ(d.device_ticks_per_s(), 1e6);
}

TEST(CsvDecoder, BadLinesAreCountedNotEmitted) {
  CsvDecoder d = Make2x2();
  const Decoded out = FeedText(d,
                               "1,2,3\n"        // too few
                               "1,2,3,4,5\n"    // too many
                               "1,2,x,4\n"      // not a number
                               "1,2,3q,4\n"     // trailing junk in a value
                               "1,nan,3,4\n"    // not finite
                               "1,inf,3,4\n"    // not finite
                               "1,,3,4\n"       // empty field
                               ",1,2,3,4\n"     // empty first field
                               "1e999,2,3,4\n"  // out of float range
                               "\x01\x02\xff\n"
                               "1,2,3,4\n");
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_EQ(out.frames[0], (std::vector<float>{1, 2, 3, 4}));
  EXPECT_EQ(d.counts().bad_value, 10u);
  EXPECT_EQ(d.counts().bad_length, 0u);
  EXPECT_EQ(d.counts().frames, 1u);
}

TEST(CsvDecoder, OversizeLineIsBadLengthAndResyncsAtTheNextNewline) {
  CsvDecoder d = Make2x2(false, 32);
  const std::string big(100, '7');
  for (std::size_t cut : {0u, 5u}) {
    const Decoded out =
        FeedText(d, "1,2,3,4\n" + big + "\n5,6,7,8\n" + big + big + "\n9,9,9,9\n", cut);
    ASSERT_EQ(out.frames.size(), 3u);
    EXPECT_EQ(out.frames[1][0], 5);
    EXPECT_EQ(out.frames[2][0], 9);
  }
  EXPECT_EQ(d.counts().bad_length, 4u);
  EXPECT_EQ(d.counts().bad_value, 0u);
  // Exactly max_line_bytes is still a line.
  CsvDecoder exact = Make2x2(false, 8);
  EXPECT_EQ(FeedText(exact, "1,2,3,44\n").frames.size(), 1u);
  EXPECT_EQ(FeedText(exact, "1,2,3,444\n").frames.size(), 0u);
  EXPECT_EQ(exact.counts().bad_length, 1u);
}

TEST(CsvDecoder, ResetDropsThePartialLine) {
  CsvDecoder d = Make2x2();
  EXPECT_TRUE(FeedText(d, "1,2,").frames.empty());
  d.Reset();
  const Decoded out = FeedText(d, "5,6,7,8\n");
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_EQ(out.frames[0][0], 5);
  EXPECT_EQ(d.counts().bad(), 0u);
}

TEST(CsvDecoder, SizeBounds) {
  EXPECT_THROW(CsvDecoder({.rows = 33, .cols = 32}), std::invalid_argument);
  EXPECT_THROW(CsvDecoder({.rows = 0, .cols = 4}), std::invalid_argument);
  CsvDecoder full({.rows = 32, .cols = 32});
  std::string line;
  for (int i = 0; i < 1024; ++i) line += std::to_string(i) + (i < 1023 ? "," : "\n");
  const Decoded out = FeedText(full, line);
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_EQ(out.frames[0][1023], 1023);
}

TEST(DecoderFactory, EveryProtocolAndItsConfigurationErrors) {
  SerialTactileParams p;
  std::string error;
  p.protocol = "csv";
  p.rows = 3;
  p.cols = 5;
  auto csv = MakeFrameDecoder(p, error);
  ASSERT_NE(csv, nullptr) << error;
  int frames = 0;
  const std::string line = "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15\n";
  csv->Feed({reinterpret_cast<const std::uint8_t*>(line.data()), line.size()},
            [&frames](const DecodedFrame& f) { frames += f.rows == 3 && f.cols == 5; });
  EXPECT_EQ(frames, 1);
  for (const char* protocol : {"dsacon32m", "framed"}) {
    p.protocol = protocol;
    EXPECT_NE(MakeFrameDecoder(p, error), nullptr) << protocol << ": " << error;
  }
  p.protocol = "framed";
  p.framed_sync = "A5 5A 01 02 03 04 05 06 07";  // 9 bytes: more than a sync may have
  EXPECT_EQ(MakeFrameDecoder(p, error), nullptr);
  EXPECT_NE(error.find("framed layout: "), std::string::npos) << error;
  p.framed_sync = "";
  EXPECT_EQ(MakeFrameDecoder(p, error), nullptr);
  EXPECT_EQ(error, "framed_sync: \"\" is not hex bytes");
}

}  // namespace
}  // namespace vtp::serial
