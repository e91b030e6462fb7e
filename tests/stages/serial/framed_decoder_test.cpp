#include "stages/serial/framed_decoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "tests/stages/serial/framed_encoder.h"

namespace vtp::serial {
namespace {

using Bytes = std::vector<std::uint8_t>;

struct Sent {
  std::uint64_t sequence, time;
  int cols;
  std::vector<double> samples;
};

enum class Cut { kAllAtOnce, kByteByByte, kRandomChunks };
constexpr Cut kCuts[] = {Cut::kAllAtOnce, Cut::kByteByByte, Cut::kRandomChunks};

FramedLayout Layout(FramedSample sample, int rows, int cols, bool big, FramedInt seq,
                    FramedInt time, FramedCrc crc, Bytes sync = {0xA5, 0x5A},
                    FramedInt count = FramedInt::kNone, bool crc_covers_sync = false) {
  FramedLayout l;
  l.sync = std::move(sync);
  l.sequence = seq;
  l.timestamp = time;
  l.ticks_per_s = time == FramedInt::kNone ? 0 : 1e6;
  l.count = count;
  l.rows = rows;
  l.cols = cols;
  l.sample = sample;
  l.big_endian = big;
  l.crc = crc;
  l.crc_covers_sync = crc_covers_sync;
  return l;
}

const std::vector<FramedLayout> kLayouts = {
    Layout(FramedSample::kU8, 16, 16, false, FramedInt::kNone, FramedInt::kNone, FramedCrc::kNone),
    Layout(FramedSample::kU12Packed, 13, 7, false, FramedInt::kU16, FramedInt::kNone,
           FramedCrc::kCrc16CcittFalse),
    Layout(FramedSample::kU12Packed, 32, 32, true, FramedInt::kU32, FramedInt::kU64,
           FramedCrc::kCrc32c, {0xA5, 0x5A}, FramedInt::kNone, true),
    Layout(FramedSample::kU16, 16, 16, false, FramedInt::kU8, FramedInt::kU32,
           FramedCrc::kCrc16CcittFalse),
    Layout(FramedSample::kU16, 32, 32, true, FramedInt::kNone, FramedInt::kNone, FramedCrc::kCrc32c,
           {0xFE, 0xED, 0x01}),
    Layout(FramedSample::kI16, 8, 0, false, FramedInt::kU16, FramedInt::kNone,
           FramedCrc::kCrc16CcittFalse, {0x7E}, FramedInt::kU16),
    Layout(FramedSample::kF32, 4, 4, true, FramedInt::kNone, FramedInt::kU32, FramedCrc::kCrc32c,
           {1, 2, 3, 4, 5, 6, 7, 8}),
    Layout(FramedSample::kF32, 1, 1024, false, FramedInt::kU32, FramedInt::kNone, FramedCrc::kNone,
           {0xA5, 0x5A}, FramedInt::kU16),
};

std::vector<double> Samples(FramedSample type, int n, std::mt19937& rng) {
  std::vector<double> s(static_cast<std::size_t>(n));
  for (double& v : s) {
    switch (type) {
      case FramedSample::kU8:
        v = rng() % 256;
        break;
      case FramedSample::kU12Packed:
        v = rng() % 4096;
        break;
      case FramedSample::kU16:
        v = rng() % 65536;
        break;
      case FramedSample::kI16:
        v = static_cast<int>(rng() % 65536) - 32768;
        break;
      case FramedSample::kF32:
        v = static_cast<float>(std::ldexp(static_cast<double>(rng()) - 2147483648.0, -20));
        break;
    }
  }
  return s;
}

std::vector<Sent> MakeFrames(const FramedLayout& l, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Sent> sent;
  for (int i = 0; i < count; ++i) {
    const int cols = l.cols > 0 ? l.cols : 1 + i * 17 % (kMaxDecodedTaxels / l.rows);
    sent.push_back({250u + static_cast<unsigned>(i), 0xFFFFFFF0ull + 1000u * i, cols,
                    Samples(l.sample, l.rows * cols, rng)});
  }
  return sent;
}

Bytes Encode(const FramedLayout& l, const Sent& s) {
  return test::FramedEncode(l, s.sequence, s.time, s.samples);
}

std::vector<DecodedFrame> FeedAll(FrameDecoder& d, const Bytes& stream, Cut cut) {
  std::vector<DecodedFrame> got;
  std::mt19937 rng(1);
  for (std::size_t i = 0; i < stream.size();) {
    std::size_t n = stream.size() - i;
    if (cut == Cut::kByteByByte) n = 1;
    if (cut == Cut::kRandomChunks) n = std::min(n, std::size_t{1} + rng() % 300);
    d.Feed(std::span(stream).subspan(i, n), [&](const DecodedFrame& f) { got.push_back(f); });
    i += n;
  }
  return got;
}

std::uint64_t Mask(FramedInt t) {
  const int bytes = test::FramedTestIntBytes(t);
  return bytes == 8 ? ~0ull : (1ull << (8 * bytes)) - 1;
}

void ExpectFrames(const std::vector<DecodedFrame>& got, const std::vector<Sent>& sent,
                  const FramedLayout& l) {
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const DecodedFrame& f = got[i];
    EXPECT_EQ(f.matrix, 0u);
    EXPECT_EQ(f.rows, l.rows);
    EXPECT_EQ(f.cols, sent[i].cols);
    EXPECT_EQ(f.has_sequence, l.sequence != FramedInt::kNone);
    if (f.has_sequence) {
      EXPECT_EQ(f.sequence, sent[i].sequence & Mask(l.sequence));
    }
    EXPECT_EQ(f.has_device_time, l.timestamp != FramedInt::kNone);
    if (f.has_device_time) {
      EXPECT_EQ(f.device_time_ticks, sent[i].time & Mask(l.timestamp));
    }
    for (std::size_t k = 0; k < sent[i].samples.size(); ++k) {
      ASSERT_EQ(f.values[k], static_cast<float>(sent[i].samples[k])) << "frame " << i << " " << k;
    }
  }
}

TEST(FramedDecoderTest, EveryLayoutInEveryCut) {
  for (std::size_t li = 0; li < kLayouts.size(); ++li) {
    const FramedLayout& l = kLayouts[li];
    ASSERT_EQ(l.Check(), "") << li;
    const auto sent = MakeFrames(l, 8, static_cast<unsigned>(li));
    Bytes stream;
    for (const Sent& s : sent) {
      const Bytes f = Encode(l, s);
      stream.insert(stream.end(), f.begin(), f.end());
    }
    for (Cut cut : kCuts) {
      SCOPED_TRACE(::testing::Message() << "layout " << li << " cut " << static_cast<int>(cut));
      FramedDecoder d(l);
      ExpectFrames(FeedAll(d, stream, cut), sent, l);
      EXPECT_EQ(d.counts().frames, sent.size());
      EXPECT_EQ(d.counts().bad(), 0u);
      EXPECT_EQ(d.counts().garbage_bytes, 0u);
      EXPECT_EQ(d.device_ticks_per_s(), l.timestamp == FramedInt::kNone ? 0 : 1e6);
    }
  }
}

TEST(FramedDecoderTest, U12PackingBitOrder) {
  auto l = Layout(FramedSample::kU12Packed, 1, 3, false, FramedInt::kNone, FramedInt::kNone,
                  FramedCrc::kNone, {0xA5});
  EXPECT_EQ(test::FramedEncode(l, 0, 0, {0xABC, 0x123, 0xDEF}),
            (Bytes{0xA5, 0xBC, 0x3A, 0x12, 0xEF, 0x0D, 0x00}));
  l.big_endian = true;
  EXPECT_EQ(test::FramedEncode(l, 0, 0, {0xABC, 0x123, 0xDEF}),
            (Bytes{0xA5, 0xAB, 0xC1, 0x23, 0xDE, 0xF0, 0x00}));
  FramedDecoder d(l);
  const auto got = FeedAll(d, Bytes{0xA5, 0xAB, 0xC1, 0x23, 0xDE, 0xF0, 0x00}, Cut::kAllAtOnce);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].values[0], 0xABC);
  EXPECT_EQ(got[0].values[1], 0x123);
  EXPECT_EQ(got[0].values[2], 0xDEF);
}

TEST(FramedDecoderTest, GarbageIsSkippedAndCounted) {
  for (const FramedLayout& l : kLayouts) {
    const auto sent = MakeFrames(l, 5, 4);
    std::mt19937 rng(6);
    Bytes stream;
    std::uint64_t garbage = 0;
    for (const Sent& s : sent) {
      const std::size_t n = rng() % 30;
      for (std::size_t k = 0; k < n; ++k) {
        const auto b = static_cast<std::uint8_t>(rng());
        stream.push_back(b == l.sync[0] ? b ^ 0x40 : b);
      }
      garbage += n;
      const Bytes f = Encode(l, s);
      stream.insert(stream.end(), f.begin(), f.end());
    }
    for (Cut cut : kCuts) {
      FramedDecoder d(l);
      ExpectFrames(FeedAll(d, stream, cut), sent, l);
      EXPECT_EQ(d.counts().garbage_bytes, garbage);
      EXPECT_EQ(d.counts().bad(), 0u);
    }
  }
}

/// Two good frames around `bad`.
FramedDecoder DecodeAround(const FramedLayout& l, const Bytes& bad, Cut cut) {
  const auto sent = MakeFrames(l, 2, 77);
  Bytes stream = Encode(l, sent[0]);
  stream.insert(stream.end(), bad.begin(), bad.end());
  const Bytes last = Encode(l, sent[1]);
  stream.insert(stream.end(), last.begin(), last.end());
  FramedDecoder d(l);
  ExpectFrames(FeedAll(d, stream, cut), sent, l);
  return d;
}

TEST(FramedDecoderTest, DamagedFramesAreCountedNeverEmitted) {
  for (std::size_t li = 0; li < kLayouts.size(); ++li) {
    const FramedLayout& l = kLayouts[li];
    const auto frames = MakeFrames(l, 1, 5);
    const Bytes good = Encode(l, frames[0]);
    for (Cut cut : kCuts) {
      SCOPED_TRACE(::testing::Message() << "layout " << li << " cut " << static_cast<int>(cut));
      if (l.crc != FramedCrc::kNone) {
        Bytes flipped = good;
        flipped[good.size() / 2] ^= 0x04;
        EXPECT_EQ(DecodeAround(l, flipped, cut).counts().bad_checksum, 1u);
        const Bytes truncated(good.begin(), good.begin() + static_cast<long>(good.size() * 2 / 3));
        EXPECT_GE(DecodeAround(l, truncated, cut).counts().bad(), 1u);
      }
      if (l.count != FramedInt::kNone) {
        const long wrong = l.cols > 0 ? l.rows * l.cols - 1 : 0;
        const Bytes bad_count = test::FramedEncode(l, 1, 1, frames[0].samples, wrong);
        EXPECT_EQ(DecodeAround(l, bad_count, cut).counts().bad_length, 1u);
        EXPECT_EQ(DecodeAround(l, test::FramedEncode(l, 1, 1, {}, 1025), cut).counts().bad_length,
                  1u);
      }
      if (l.sample == FramedSample::kF32) {
        for (double v :
             {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
              -std::numeric_limits<double>::infinity()}) {
          auto samples = frames[0].samples;
          samples[samples.size() - 1] = v;
          EXPECT_EQ(DecodeAround(l, test::FramedEncode(l, 1, 1, samples), cut).counts().bad_value,
                    1u);
        }
      }
    }
  }
}

TEST(FramedDecoderTest, VariableColumnsMustBeAMultipleOfRows) {
  const FramedLayout& l = kLayouts[5];  // rows 8, cols from the count field
  ASSERT_EQ(l.cols, 0);
  const Bytes odd = test::FramedEncode(l, 1, 1, std::vector<double>(12, 3.0));
  EXPECT_EQ(DecodeAround(l, odd, Cut::kAllAtOnce).counts().bad_length, 1u);
}

TEST(FramedDecoderTest, LayoutCheck) {
  const FramedLayout ok = kLayouts[3];
  EXPECT_EQ(ok.Check(), "");
  auto bad = [&](auto change) {
    FramedLayout l = ok;
    change(l);
    return l.Check();
  };
  EXPECT_NE(bad([](FramedLayout& l) { l.sync.clear(); }), "");
  EXPECT_NE(bad([](FramedLayout& l) { l.sync.assign(9, 0xA5); }), "");
  EXPECT_NE(bad([](FramedLayout& l) { l.rows = 33, l.cols = 32; }), "");
  EXPECT_NE(bad([](FramedLayout& l) { l.rows = 0; }), "");
  EXPECT_NE(bad([](FramedLayout& l) { l.cols = 0; }), "");  // without a count field
  EXPECT_NE(bad([](FramedLayout& l) { l.ticks_per_s = 0; }), "");
  EXPECT_NE(bad([](FramedLayout& l) { l.timestamp = FramedInt::kU16; }), "");
  EXPECT_NE(bad([](FramedLayout& l) { l.sequence = FramedInt::kU64; }), "");
  EXPECT_NE(bad([](FramedLayout& l) { l.count = FramedInt::kU32; }), "");
  EXPECT_THROW(FramedDecoder(FramedLayout{}), std::invalid_argument);  // rows 0
}

TEST(FramedDecoderTest, ParsesParameterSpellings) {
  Bytes b;
  EXPECT_TRUE(ParseHexBytes("A5 5A", &b));
  EXPECT_EQ(b, (Bytes{0xA5, 0x5A}));
  EXPECT_TRUE(ParseHexBytes("0xde,0xAD:be ef", &b));
  EXPECT_EQ(b, (Bytes{0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_FALSE(ParseHexBytes("A5 5", &b));
  EXPECT_FALSE(ParseHexBytes("G1", &b));
  EXPECT_FALSE(ParseHexBytes("", &b));
  FramedInt i{};
  EXPECT_TRUE(ParseFramedInt("u32", &i));
  EXPECT_EQ(i, FramedInt::kU32);
  EXPECT_FALSE(ParseFramedInt("u24", &i));
  FramedSample s{};
  EXPECT_TRUE(ParseFramedSample("u12", &s));
  EXPECT_EQ(s, FramedSample::kU12Packed);
  FramedCrc c{};
  EXPECT_TRUE(ParseFramedCrc("crc32c", &c));
  EXPECT_EQ(c, FramedCrc::kCrc32c);
}

}  // namespace
}  // namespace vtp::serial
