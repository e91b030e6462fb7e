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
  /// The same chain again without the clock reads between steps (each costs ~40 ns here),
  /// from a fresh start (new stages: the calibrator is built at the first frame, as in
  /// the variants' timed span), timed as a whole per frame in the thread's CPU time
  /// (preemptions left out, like the CPU per frame it is compared with).
  double untimed_total_ns = 0;
  double first_frame_ns = 0;  ///< of the untimed loop's: its first frame builds the calibrator
  /// MeasureBothFingersUntimed's, best of the rounds: the framework-free cost the
  /// overheads are taken from.
  double both_fingers_untimed_ns = 0;
  std::int64_t frames = 0;
};

/// Runs `frames` frames of finger 0 (virtual origins, the first camera pose).
StepCosts MeasureStepCosts(std::int64_t frames, int dds_domain);

/// Both fingers' chains at once, each as plain calls in its own thread (the untimed loop of
/// MeasureStepCosts), `frames` each: CPU time per frame. The variants run the fingers on
/// the machine's two cores at once, and cores that share caches, memory and (on a VM)
/// possibly a physical core slow the algorithms themselves; this is their cost so, the
/// baseline that leaves only the framework's.
double MeasureBothFingersUntimed(std::int64_t frames, int dds_domain);

}  // namespace vtp::bench
