// False slips in the sweep's 60 s static hold (tests/testing/tactile_sweep.h) at other
// placements than the sweep's own: each hold at another position and start time
// (Grid::hold_placements). With the noise-scaled slip test (ShearSlip slip_noise_k 7) and
// ContactFeatures' centroid_above_break, the lab preset's mismatched sensor calibrated with
// the crosstalk kernel still raises false slips at some placements: a faint blob of taxels
// above the break threshold (and below the make) that a flickering rim taxel connects to
// the region joins it with up to make − break each and jumps the centroid by tens of µm.
// With centroid_above_make those taxels weigh 0. docs/accuracy.md has the full measurement
// (10 sensors × 4 placements); this test holds the traced cases.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/testing/tactile_sweep.h"

namespace vtp::sweep {
namespace {

struct Hold {
  Condition condition;
  std::int64_t seed;
  int placement;
};

/// False slips in the hold of `h` with the noise-scaled test and the centroid above the
/// break (`above_make` false) or above the make threshold.
int FalseSlips(const Hold& h, const CalibrationData& cal, bool above_make) {
  Grid g;
  g.slip_trials = false;
  g.hold_s = 60;
  g.hold_first_placement = h.placement;
  g.hold_placements = h.placement + 1;
  g.slip_noise_k = 7;
  g.centroid_above_break = true;
  g.centroid_above_make = above_make;
  const Samples s = MeasureSlip(h.condition, cal, h.seed, g);
  EXPECT_EQ(s.hold_s, 60);
  return s.hold_false_slips;
}

TEST(SlipHoldPlacements, AboveTheMakeThresholdTheHoldsRaiseNoFalseSlip) {
  const WorkDirectory dir("vtp_slip_hold_placements");
  const Hold holds[] = {
      {KernelConditions()[0], 7, 2},    // mismatch+kernel: 7 false slips above the break
      {MonotoneConditions()[1], 3, 3},  // mismatch+monotone+kernel: 33
  };
  for (const Hold& h : holds) {
    const CalibrationData cal = Calibrate(h.condition, h.seed, dir.path());
    const int above_break = FalseSlips(h, cal, false);
    const int above_make = FalseSlips(h, cal, true);
    std::printf(
        "[ measured ] %s sensor %lld placement %d: false slips in 60 s, centroid above "
        "the break %d, above the make %d\n",
        h.condition.name.c_str(), static_cast<long long>(h.seed), h.placement, above_break,
        above_make);
    EXPECT_GT(above_break, 0) << h.condition.name << " sensor " << h.seed;
    EXPECT_EQ(above_make, 0) << h.condition.name << " sensor " << h.seed;
  }
}

}  // namespace
}  // namespace vtp::sweep
