#include "stages/io/frame_sink.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "pipeline/params.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

TactileFrame Frame(int rows, int cols, float fill) {
  TactileFrame f;
  f.rows = rows;
  f.cols = cols;
  f.pitch_m = 0.005;
  for (int i = 0; i < std::min(f.size(), kMaxTaxels); ++i) {
    f.values[static_cast<std::size_t>(i)] = fill;
  }
  return f;
}

TEST(FrameSink, CountsFramesAndSkipsMalformedOnes) {
  FrameSink sink(FrameSinkParams{});
  testing::StageHarness h(sink);
  h.Feed("frames", Frame(4, 4, 1));
  h.Feed("frames", Frame(0, 4, 1));    // no rows: malformed
  h.Feed("frames", Frame(64, 64, 1));  // more taxels than a frame holds
  h.Feed("frames", Frame(4, 4, 2));
  h.ProcessAll();
  EXPECT_EQ(sink.received(), 2u);
  EXPECT_EQ(sink.metrics().bad_inputs.Get(), 2u);
}

TEST(FrameSink, ChecksumDependsOnContent) {
  FrameSink a(FrameSinkParams{}), b(FrameSinkParams{}), c(FrameSinkParams{});
  testing::StageHarness ha(a), hb(b), hc(c);
  ha.Feed("frames", Frame(4, 4, 1));
  hb.Feed("frames", Frame(4, 4, 1));
  hc.Feed("frames", Frame(4, 4, 3));
  ha.ProcessAll();
  hb.ProcessAll();
  hc.ProcessAll();
  EXPECT_EQ(a.checksum(), b.checksum());
  EXPECT_NE(a.checksum(), c.checksum());
}

TEST(FrameSink, RejectsNegativePrintEvery) {
  EXPECT_NO_THROW(ValidateParams(FrameSinkParams{0}));
  EXPECT_CONFIG_ERROR(ValidateParams(FrameSinkParams{-1}), "print_every",
                      "print_every = -1: must be >= 0");
}

}  // namespace
}  // namespace vtp
