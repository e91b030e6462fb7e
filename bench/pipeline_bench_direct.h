#pragma once
/// @file
/// The cost of the work itself: one finger's chain called as plain functions in one
/// thread, each step timed, no framework. It says how much of a frame's time is the
/// stages' and how much the framework's, in either variant.

#include <array>
#include <cstdint>
#include <string>

#include "bench/pipeline_bench_common.h"

namespace vtp::bench {

struct StepCosts {
  static constexpr int kSteps = 6;
  static constexpr std::array<const char*, kSteps> kNames = {
      "calibration", "features", "tactile_servo", "visual_servo", "fusion", "dds_publish"};
  std::array<double, kSteps> mean_ns{};  ///< per frame that reached the step
  double total_ns = 0;                   ///< sum of the steps: one frame's work
  /// The same loop again without the clock reads between steps (each costs ~40 ns here),
  /// timed as a whole per frame in the thread's CPU time (preemptions left out, like the
  /// CPU per frame it is compared with): the framework-free cost the overheads are taken from.
  double untimed_total_ns = 0;
  std::int64_t frames = 0;
};

/// Runs `frames` frames of finger 0 (virtual origins, the first camera pose).
StepCosts MeasureStepCosts(std::int64_t frames, int dds_domain);

}  // namespace vtp::bench
