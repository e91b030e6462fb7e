#include "stages/serial/dsacon32m_decoder.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "tests/stages/serial/dsacon32m_encoder.h"

namespace vtp::serial {
namespace {

using Bytes = std::vector<std::uint8_t>;

struct Sent {
  std::uint32_t timestamp;
  std::vector<std::uint16_t> texels;  // all matrices
};

struct Got {
  std::uint32_t matrix;
  int rows, cols;
  std::uint64_t time;
  std::vector<float> values;
};

enum class Cut { kAllAtOnce, kByteByByte, kRandomChunks };

std::vector<Got> FeedAll(FrameDecoder& d, const Bytes& stream, Cut cut, unsigned seed = 1) {
  std::vector<Got> got;
  const FrameDecoder::OnFrame on = [&](const DecodedFrame& f) {
    EXPECT_TRUE(f.has_device_time);
    EXPECT_FALSE(f.has_sequence);
    got.push_back({f.matrix, f.rows, f.cols, f.device_time_ticks,
                   std::vector<float>(f.values.begin(), f.values.begin() + f.rows * f.cols)});
  };
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < stream.size();) {
    std::size_t n = stream.size() - i;
    if (cut == Cut::kByteByByte) n = 1;
    if (cut == Cut::kRandomChunks) n = std::min(n, std::size_t{1} + rng() % 700);
    d.Feed(std::span(stream).subspan(i, n), on);
    i += n;
  }
  return got;
}

/// Every sent frame came out once per matrix, in order, values exact.
void ExpectFrames(const std::vector<Got>& got, const std::vector<Sent>& sent,
                  const std::vector<DsaconMatrixSize>& matrices) {
  ASSERT_EQ(got.size(), sent.size() * matrices.size());
  std::size_t g = 0;
  for (const Sent& s : sent) {
    std::size_t offset = 0;
    for (std::size_t m = 0; m < matrices.size(); ++m, ++g) {
      const Got& f = got[g];
      EXPECT_EQ(f.matrix, m);
      EXPECT_EQ(f.rows, matrices[m].rows);
      EXPECT_EQ(f.cols, matrices[m].cols);
      EXPECT_EQ(f.time, s.timestamp);
      const auto cells = static_cast<std::size_t>(matrices[m].rows * matrices[m].cols);
      for (std::size_t i = 0; i < cells; ++i) {
        ASSERT_EQ(f.values[i], static_cast<float>(s.texels[offset + i])) << "matrix " << m;
      }
      offset += cells;
    }
  }
}

Dsacon32mConfig Config(std::vector<DsaconMatrixSize> m) {
  Dsacon32mConfig c;
  c.matrices = std::move(m);
  return c;
}

std::vector<Sent> MakeFrames(const Dsacon32mConfig& c, int count, unsigned seed) {
  std::vector<Sent> sent;
  for (int i = 0; i < count; ++i) {
    sent.push_back({static_cast<std::uint32_t>(1000 + 33 * i + (i == count - 1 ? 0xFFFF0000u : 0)),
                    test::DsaconTestTexels(static_cast<std::size_t>(c.TotalTexels()),
                                           seed + static_cast<unsigned>(i))});
  }
  return sent;
}

const std::vector<std::vector<DsaconMatrixSize>> kShapes = {
    {{14, 6}, {13, 6}, {14, 6}, {13, 6}, {14, 6}, {13, 6}},  // the SDH-2
    {{1, 1}},
    {{16, 16}},
    {{32, 32}},
    {{1, 1024}, {1024, 1}, {7, 3}},
};

TEST(Dsacon32mDecoderTest, PlainAndRleFramesInEveryCut) {
  for (const auto& shape : kShapes) {
    const Dsacon32mConfig config = Config(shape);
    for (bool rle : {false, true}) {
      const auto sent = MakeFrames(config, 5, 11);
      Bytes stream;
      for (const Sent& s : sent) {
        const Bytes packet = test::DsaconEncodeFrame(s.timestamp, rle, s.texels);
        stream.insert(stream.end(), packet.begin(), packet.end());
      }
      for (Cut cut : {Cut::kAllAtOnce, Cut::kByteByByte, Cut::kRandomChunks}) {
        SCOPED_TRACE(::testing::Message() << "texels " << config.TotalTexels() << " rle " << rle
                                          << " cut " << static_cast<int>(cut));
        Dsacon32mDecoder d(config);
        ExpectFrames(FeedAll(d, stream, cut), sent, shape);
        EXPECT_EQ(d.counts().frames, sent.size() * shape.size());
        EXPECT_EQ(d.counts().bad(), 0u);
        EXPECT_EQ(d.counts().garbage_bytes, 0u);
        EXPECT_EQ(d.counts().other_packets, 0u);
      }
    }
  }
}

TEST(Dsacon32mDecoderTest, GarbageBetweenFramesIsSkippedAndCounted) {
  const Dsacon32mConfig config;  // the SDH-2
  const auto sent = MakeFrames(config, 6, 3);
  std::mt19937 rng(5);
  Bytes stream;
  std::uint64_t garbage = 0;
  for (const Sent& s : sent) {
    const std::size_t n = rng() % 40;
    for (std::size_t k = 0; k < n; ++k) {
      auto b = static_cast<std::uint8_t>(rng());
      stream.push_back(b == 0xAA ? 0x55 : b);  // no preamble byte: exact count
    }
    garbage += n;
    const Bytes packet = test::DsaconEncodeFrame(s.timestamp, true, s.texels);
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  stream.insert(stream.end(), {0x1B, 0x5B, 0x35, 0x6E});  // the controller's power-up code
  garbage += 4;
  for (Cut cut : {Cut::kAllAtOnce, Cut::kByteByByte, Cut::kRandomChunks}) {
    Dsacon32mDecoder d(config);
    ExpectFrames(FeedAll(d, stream, cut), sent, config.matrices);
    EXPECT_EQ(d.counts().garbage_bytes, garbage);
    EXPECT_EQ(d.counts().bad(), 0u);
  }
}

TEST(Dsacon32mDecoderTest, PreambleBytesInGarbageCostNoGoodFrame) {
  const Dsacon32mConfig config = Config({{16, 16}});
  const auto sent = MakeFrames(config, 4, 9);
  Bytes stream;
  const Bytes junk[] = {{0xAA}, {0xAA, 0xAA}, {0xAA, 0xAA, 0xAA}, {0xAA, 0xAA, 0xAA, 0x00, 0x07}};
  for (std::size_t i = 0; i < sent.size(); ++i) {
    stream.insert(stream.end(), junk[i].begin(), junk[i].end());
    const Bytes packet = test::DsaconEncodeFrame(sent[i].timestamp, i % 2 == 0, sent[i].texels);
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  for (Cut cut : {Cut::kAllAtOnce, Cut::kByteByByte, Cut::kRandomChunks}) {
    Dsacon32mDecoder d(config);
    ExpectFrames(FeedAll(d, stream, cut), sent, config.matrices);
  }
}

/// Frames 0, 2 good around `bad`; returns the decoder after the whole stream.
Dsacon32mDecoder DecodeAround(const Bytes& bad, const std::vector<Sent>& sent,
                              const Dsacon32mConfig& config, Cut cut) {
  Bytes stream = test::DsaconEncodeFrame(sent[0].timestamp, true, sent[0].texels);
  stream.insert(stream.end(), bad.begin(), bad.end());
  const Bytes last = test::DsaconEncodeFrame(sent[1].timestamp, false, sent[1].texels);
  stream.insert(stream.end(), last.begin(), last.end());
  Dsacon32mDecoder d(config);
  ExpectFrames(FeedAll(d, stream, cut), sent, config.matrices);
  return d;
}

TEST(Dsacon32mDecoderTest, DamagedFramesAreCountedNeverEmitted) {
  const Dsacon32mConfig config;
  const auto sent = MakeFrames(config, 2, 21);
  const auto texels = test::DsaconTestTexels(static_cast<std::size_t>(config.TotalTexels()), 4);
  const Bytes good = test::DsaconEncodeFrame(77, false, texels);
  for (Cut cut : {Cut::kAllAtOnce, Cut::kByteByByte, Cut::kRandomChunks}) {
    SCOPED_TRACE(static_cast<int>(cut));
    Bytes flipped = good;
    flipped[200] ^= 0x10;
    EXPECT_EQ(DecodeAround(flipped, sent, config, cut).counts().bad_checksum, 1u);

    const Bytes truncated(good.begin(), good.begin() + 500);
    EXPECT_GE(DecodeAround(truncated, sent, config, cut).counts().bad(), 1u);

    Bytes oversize = good;
    oversize[4] = 0xFF;
    oversize[5] = 0x7F;
    const auto d = DecodeAround(oversize, sent, config, cut);
    EXPECT_EQ(d.counts().bad_length, 1u);

    std::vector<std::uint16_t> high = texels;
    high[100] = 4096;
    EXPECT_EQ(
        DecodeAround(test::DsaconEncodeFrame(1, false, high), sent, config, cut).counts().bad_value,
        1u);

    auto units = test::DsaconRleUnits(texels);
    units.push_back(0x1123);  // one texel too many
    const Bytes overfull = test::DsaconEncodePacket(0, test::DsaconFramePayload(2, true, units));
    EXPECT_EQ(DecodeAround(overfull, sent, config, cut).counts().bad_value, 1u);
    units.resize(units.size() - 2);  // short of the last run
    const Bytes underfull = test::DsaconEncodePacket(0, test::DsaconFramePayload(3, true, units));
    EXPECT_EQ(DecodeAround(underfull, sent, config, cut).counts().bad_value, 1u);

    const Bytes plain_short = test::DsaconEncodePacket(
        0, test::DsaconFramePayload(4, false,
                                    std::vector<std::uint16_t>(texels.begin() + 1, texels.end())));
    EXPECT_EQ(DecodeAround(plain_short, sent, config, cut).counts().bad_length, 1u);
  }
}

TEST(Dsacon32mDecoderTest, RepliesAreOtherPackets) {
  const Dsacon32mConfig config;
  const auto sent = MakeFrames(config, 2, 8);
  Bytes replies = test::DsaconEncodePacket(0x03, {0x00, 0x00});  // SetFramerate: E_SUCCESS
  const Bytes empty = test::DsaconEncodePacket(0x06, {});        // no payload, no CRC
  replies.insert(replies.end(), empty.begin(), empty.end());
  const Bytes info = test::DsaconEncodePacket(0x0B, Bytes(52, 0x01));  // a matrix info
  replies.insert(replies.end(), info.begin(), info.end());
  const auto d = DecodeAround(replies, sent, config, Cut::kByteByByte);
  EXPECT_EQ(d.counts().other_packets, 3u);
  EXPECT_EQ(d.counts().bad(), 0u);
  EXPECT_EQ(d.counts().garbage_bytes, 0u);
}

TEST(Dsacon32mDecoderTest, StartAndStopCommandsAreSetFramerate) {
  Dsacon32mConfig config;
  config.rle = true;
  config.framerate = 1;
  const Dsacon32mDecoder d(config);
  EXPECT_EQ(d.StartCommand(), test::DsaconEncodePacket(0x03, {0x81, 0x01, 0x00}));
  EXPECT_EQ(d.StopCommand(), test::DsaconEncodePacket(0x03, {0x01, 0x00, 0x00}));
  EXPECT_EQ(d.device_ticks_per_s(), 1000.0);
  config.rle = false;
  config.framerate = 300;
  EXPECT_EQ(Dsacon32mDecoder(config).StartCommand(),
            test::DsaconEncodePacket(0x03, {0x80, 0x2C, 0x01}));
}

TEST(Dsacon32mDecoderTest, ResetForgetsAPartialFrame) {
  const Dsacon32mConfig config = Config({{4, 4}});
  const auto sent = MakeFrames(config, 1, 2);
  const Bytes packet = test::DsaconEncodeFrame(sent[0].timestamp, false, sent[0].texels);
  Dsacon32mDecoder d(config);
  FeedAll(d, Bytes(packet.begin(), packet.begin() + 20), Cut::kAllAtOnce);
  d.Reset();
  ExpectFrames(FeedAll(d, packet, Cut::kAllAtOnce), sent, config.matrices);
  EXPECT_EQ(d.counts().bad(), 0u);
}

TEST(Dsacon32mDecoderTest, ConfigCheck) {
  EXPECT_EQ(Dsacon32mConfig().Check(), "");
  EXPECT_EQ(Dsacon32mConfig().TotalTexels(), 486);
  EXPECT_NE(Config({}).Check(), "");
  EXPECT_NE(Config({{33, 32}}).Check(), "");
  EXPECT_NE(Config({{0, 5}}).Check(), "");
  EXPECT_NE(Config(std::vector<DsaconMatrixSize>(17, {1, 1})).Check(), "");
  EXPECT_THROW(Dsacon32mDecoder(Config({{64, 64}})), std::invalid_argument);
}

}  // namespace
}  // namespace vtp::serial
