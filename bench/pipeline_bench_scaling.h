#pragma once
/// @file
/// pipeline_bench's scaling table: the tactile chain of 1, 2, 4, 8 arrays of 8×8, 16×16
/// and 32×32 taxels, free-running, with throughput per core and CPU per frame, so that
/// the cost's growth with sensors and taxels is visible.

#include <cstdint>
#include <vector>

namespace vtp::bench {

struct ScalingOptions {
  std::vector<int> arrays{1, 2, 4, 8};
  std::vector<int> taxels_per_side{8, 16, 32, 64};
  /// Frames per run, shared among the arrays: the same work whatever the number of
  /// arrays, and at 8 arrays still 20 000 per array, so that each chain's start (thread,
  /// first touches of its pools and calibration state, taring frames) is a small part of
  /// its run. With 24 000 (3 000 per array at 8) the start made 8 arrays look 22-33 %
  /// dearer per frame than one; with 120 000, 5-7 % (docs/benchmarks.md).
  std::int64_t frames = 160'000;
};

/// Runs the table and prints it; 1 when a run failed.
int RunScalingTable(const ScalingOptions& options);

}  // namespace vtp::bench
