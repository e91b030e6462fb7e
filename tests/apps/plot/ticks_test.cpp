#include "apps/plot/ticks.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vtp::plot {
namespace {

TEST(PlotTicks, StepsAreOneTwoOrFiveTimesAPowerOfTenAndCoverTheRange) {
  const Ticks t = NiceTicks({0.13, 2.91}, 6);
  EXPECT_DOUBLE_EQ(t.step, 0.5);
  EXPECT_DOUBLE_EQ(t.range.lo, 0.0);
  EXPECT_DOUBLE_EQ(t.range.hi, 3.0);
  ASSERT_EQ(t.values.size(), 7u);
  EXPECT_DOUBLE_EQ(t.values.back(), 3.0);
  EXPECT_EQ(t.decimals, 1);
  EXPECT_EQ(FormatTick(t.values[3], t.decimals), "1.5");

  const Ticks small = NiceTicks({-0.0042, 0.0061}, 5);
  EXPECT_DOUBLE_EQ(small.step, 0.002);
  EXPECT_LE(small.range.lo, -0.0042);
  EXPECT_GE(small.range.hi, 0.0061);
  EXPECT_EQ(small.decimals, 3);
  EXPECT_EQ(NiceTicks({0, 4000}, 4).step, 1000);
}

TEST(PlotTicks, KeptRangesGetTicksInsideThem) {
  const Ticks t = NiceTicks({-3.3, 7.7}, 5, true);
  EXPECT_DOUBLE_EQ(t.range.lo, -3.3);
  EXPECT_DOUBLE_EQ(t.range.hi, 7.7);
  EXPECT_DOUBLE_EQ(t.values.front(), -2);
  EXPECT_DOUBLE_EQ(t.values.back(), 6);
}

TEST(PlotTicks, DegenerateAndEmptyRangesBecomeUsable) {
  RangeBuilder none;
  EXPECT_TRUE(none.empty());
  EXPECT_GT(Normalised(none).span(), 0);
  RangeBuilder one;
  one.Include(NAN);  // skipped
  one.Include(2.5);
  const Range r = Normalised(one, 0);
  EXPECT_DOUBLE_EQ(r.lo, 1.5);
  EXPECT_DOUBLE_EQ(r.hi, 3.5);
  EXPECT_EQ(FormatTick(-0.0001, 2), "0.00");  // never "-0.00"
}

}  // namespace
}  // namespace vtp::plot
