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
  std::int64_t frames = 24'000;  ///< frames per run, shared among the arrays
};

/// Runs the table and prints it; 1 when a run failed.
int RunScalingTable(const ScalingOptions& options);

}  // namespace vtp::bench
